// Simulation speed (issue 4, item 6: at least 30 frame-sets/s for three 640x480 cameras on one
// core), side by side in one run:
//  - FaceTake: a whole frame-set of the standard preset on the default face and the paper's
//    rig (sequential deformation, truth visibility, three jittered passes per camera, sensor);
//  - Rasterizer: the image formation alone (three passes, sensor, three cameras);
//  - NaiveBaseline: the same image formation by a straightforward rasteriser: every vertex
//    through Camera::Project in double precision, no back-face culling, every pixel of each
//    triangle's bounding box tested with barycentric coordinates computed from scratch, normals
//    interpolated and shaded per pixel, every disc tested at every fragment, full-frame clears.
// OpenCV runs single-threaded (cv::setNumThreads(1)). Ratios of CPU time (the machine may be
// shared) are printed at the end.

#include <benchmark/benchmark.h>

#include <iostream>
#include <map>
#include <opencv2/core/utility.hpp>

#include "facecap/camera/standard_rigs.h"
#include "facecap/sim/face_performer.h"
#include "facecap/sim/face_take.h"
#include "facecap/sim/rasterizer.h"
#include "facecap/sim/sensor.h"

namespace facecap {
namespace {

constexpr int kPasses = 3;

struct Scene {
  Rig rig = MakePaperRig();
  FacePerformer performer{DefaultFaceModel()};
  RenderMesh mesh;
  std::vector<RenderDisc> discs;
  RenderLighting lighting;

  Scene() {
    // The happy face turned 20 degrees, where the cameras aim.
    const PerformerShape shape = performer.Deform(performer.Expression("happiness"));
    const Eigen::Matrix3d rotation =
        Eigen::Vector3d(1, -1, -1).asDiagonal() *
        Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d translation = StandardRigTargetInRig(rig);
    mesh.triangles = performer.triangles();
    for (size_t v = 0; v < shape.vertices.size(); ++v) {
      mesh.positions_in_rig.push_back((rotation * shape.vertices[v] + translation).cast<float>());
      mesh.normals_in_rig.push_back((rotation * shape.vertex_normals[v]).cast<float>());
      mesh.albedo.push_back(0.55f);
    }
    for (size_t m = 0; m < shape.marker_positions.size(); ++m) {
      discs.push_back({(rotation * shape.marker_positions[m] + translation).cast<float>(),
                       static_cast<float>(performer.markers()[m].diameter_mm / 2),
                       (rotation * shape.marker_normals[m]).cast<float>(), 1.0f});
    }
    AssignDiscsToTriangles(discs, 2.0f, mesh);
  }
};

const Scene& TheScene() {
  static const Scene scene;
  return scene;
}

// The straightforward rasteriser of the baseline (see the top of the file).
class NaiveRasterizer {
 public:
  explicit NaiveRasterizer(const Camera& camera)
      : camera_(camera),
        depth_(camera.image_height, camera.image_width, CV_32FC1),
        image_(camera.image_height, camera.image_width, CV_32FC1) {}

  void Draw(const RenderMesh& mesh, const std::vector<RenderDisc>& discs,
            const RenderLighting& lighting, const Eigen::Vector2d& jitter) {
    depth_.setTo(0);
    image_.setTo(lighting.background_top_dn);
    std::vector<Eigen::Vector3d> projected(mesh.positions_in_rig.size());
    for (size_t v = 0; v < projected.size(); ++v) {
      const Eigen::Vector3d point = mesh.positions_in_rig[v].cast<double>();
      const std::optional<Eigen::Vector2d> pixel = camera_.Project(point);
      const double z = (camera_.cam_from_rig * point).z();
      projected[v] = pixel ? Eigen::Vector3d(pixel->x() + jitter.x(), pixel->y() + jitter.y(), z)
                           : Eigen::Vector3d(0, 0, -1);
    }
    const Eigen::Vector3d to_light = lighting.to_light_in_rig.cast<double>();
    for (const Eigen::Vector3i& triangle : mesh.triangles) {
      const Eigen::Vector3d &a = projected[triangle[0]], &b = projected[triangle[1]],
                            &c = projected[triangle[2]];
      if (a.z() <= 0 || b.z() <= 0 || c.z() <= 0) continue;
      const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
      const int x1 = std::min(camera_.image_width - 1,
                              static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
      const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
      const int y1 = std::min(camera_.image_height - 1,
                              static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
      const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
      if (std::abs(area) < 1e-12) continue;
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const double wa = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area;
          const double wb = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / area;
          const double wc = 1 - wa - wb;
          if (wa < 0 || wb < 0 || wc < 0) continue;
          const double inverse_depth = wa / a.z() + wb / b.z() + wc / c.z();
          if (inverse_depth <= depth_.at<float>(y, x)) continue;
          depth_.at<float>(y, x) = static_cast<float>(inverse_depth);
          const double pa = wa / a.z() / inverse_depth, pb = wb / b.z() / inverse_depth,
                       pc = wc / c.z() / inverse_depth;
          const Eigen::Vector3d normal = (pa * mesh.normals_in_rig[triangle[0]].cast<double>() +
                                          pb * mesh.normals_in_rig[triangle[1]].cast<double>() +
                                          pc * mesh.normals_in_rig[triangle[2]].cast<double>())
                                             .normalized();
          const Eigen::Vector3d point = pa * mesh.positions_in_rig[triangle[0]].cast<double>() +
                                        pb * mesh.positions_in_rig[triangle[1]].cast<double>() +
                                        pc * mesh.positions_in_rig[triangle[2]].cast<double>();
          double albedo = pa * mesh.albedo[triangle[0]] + pb * mesh.albedo[triangle[1]] +
                          pc * mesh.albedo[triangle[2]];
          for (const RenderDisc& disc : discs) {
            if ((point - disc.centre_in_rig.cast<double>()).norm() < disc.radius_mm) {
              albedo = disc.albedo;
            }
          }
          const double light =
              lighting.ambient + (1 - lighting.ambient) * std::max(0.0, normal.dot(to_light));
          image_.at<float>(y, x) = static_cast<float>(lighting.white_dn * light * albedo);
        }
      }
    }
  }
  const cv::Mat& image() const { return image_; }

 private:
  Camera camera_;
  cv::Mat depth_, image_;
};

void BM_FaceTake(benchmark::State& state) {
  const Scene& scene = TheScene();
  FaceTakeOptions options;
  options.target_in_rig = StandardRigTargetInRig(scene.rig);
  FaceTakeRenderer renderer(scene.rig, scene.performer, options);
  int frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderer.Render(frame).images.data());
    frame = (frame + 1) % options.frames;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("frame-sets");
}
BENCHMARK(BM_FaceTake)->Unit(benchmark::kMillisecond)->MinTime(3);

void BM_Rasterizer(benchmark::State& state) {
  const Scene& scene = TheScene();
  std::vector<Rasterizer> rasterizers;
  std::vector<Sensor> sensors;
  for (const Camera& camera : scene.rig.cameras) {
    rasterizers.emplace_back(camera);
    sensors.emplace_back(camera, SensorOptions());
  }
  SimRandom random(1);
  for (auto _ : state) {
    for (size_t c = 0; c < rasterizers.size(); ++c) {
      rasterizers[c].BeginFrame();
      for (int p = 0; p < kPasses; ++p) {
        rasterizers[c].DrawPass({&scene.mesh}, scene.discs, scene.lighting,
                                Eigen::Vector2f(0.3f * p - 0.3f, 0.2f * p - 0.2f), 1.0f / kPasses);
      }
      benchmark::DoNotOptimize(sensors[c].Expose(rasterizers[c].radiance(), random).data);
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("frame-sets");
}
BENCHMARK(BM_Rasterizer)->Unit(benchmark::kMillisecond)->MinTime(3);

void BM_NaiveBaseline(benchmark::State& state) {
  const Scene& scene = TheScene();
  std::vector<NaiveRasterizer> rasterizers;
  std::vector<Sensor> sensors;
  for (const Camera& camera : scene.rig.cameras) {
    rasterizers.emplace_back(camera);
    sensors.emplace_back(camera, SensorOptions());
  }
  SimRandom random(1);
  for (auto _ : state) {
    for (size_t c = 0; c < rasterizers.size(); ++c) {
      cv::Mat accumulated(rasterizers[c].image().size(), CV_32FC1, cv::Scalar(0));
      for (int p = 0; p < kPasses; ++p) {
        rasterizers[c].Draw(scene.mesh, scene.discs, scene.lighting,
                            Eigen::Vector2d(0.3 * p - 0.3, 0.2 * p - 0.2));
        accumulated += rasterizers[c].image() / kPasses;
      }
      benchmark::DoNotOptimize(sensors[c].Expose(accumulated, random).data);
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("frame-sets");
}
BENCHMARK(BM_NaiveBaseline)->Unit(benchmark::kMillisecond)->MinTime(3);

// Prints as usual and keeps each benchmark's CPU time per frame-set for the ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      // Names carry options ("BM_FaceTake/min_time:3.000"); the unit is ms.
      const std::string name = run.benchmark_name();
      cpu_s_[name.substr(0, name.find('/'))] = run.GetAdjustedCPUTime() / 1e3;
    }
  }
  void PrintRatios() const {
    const double face = cpu_s_.at("BM_FaceTake"), raster = cpu_s_.at("BM_Rasterizer");
    const double naive = cpu_s_.at("BM_NaiveBaseline");
    std::cout << "\nframe-sets/s of CPU time (3 cameras, 640x480, one core):\n"
              << "  FaceTake (whole frame-set)   " << 1 / face << "\n"
              << "  Rasterizer (images)          " << 1 / raster << "\n"
              << "  NaiveBaseline (images)       " << 1 / naive << "\n"
              << "  Rasterizer / NaiveBaseline   " << naive / raster << "x faster\n";
  }

 private:
  std::map<std::string, double> cpu_s_;
};

}  // namespace
}  // namespace facecap

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  facecap::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.PrintRatios();
  benchmark::Shutdown();
  return 0;
}
