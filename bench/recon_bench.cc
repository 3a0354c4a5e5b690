// Per-frame reconstruction of 60 markers seen by the paper's three cameras (0.1 px noise):
// facecap's epipolar-indexed correspondence against the brute force (every combination of one
// or no detection per camera triangulated and scored, then accepted greedily, largest first and
// cheapest first). And triangulation alone against OpenCV's cv::triangulatePoints for 2 views.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <opencv2/calib3d.hpp>

#include "facecap/camera/standard_rigs.h"
#include "facecap/camera/triangulation.h"
#include "facecap/recon/face_points_scene.h"
#include "facecap/recon/reconstruction.h"

namespace {

using facecap::TriangulationView;

const facecap::Rig& PaperRig() {
  static const facecap::Rig rig = facecap::MakePaperRig();
  return rig;
}

const facecap::FacePointsScene& Scene() {
  static const facecap::FacePointsScene scene = [] {
    facecap::FacePointsSceneOptions options;
    options.noise_px = 0.1;
    return facecap::MakeFacePointsScene(PaperRig(), options);
  }();
  return scene;
}

void BM_Reconstruct(benchmark::State& state) {
  facecap::Reconstructor reconstructor(PaperRig());
  facecap::FrameReconstruction frame;
  for (auto _ : state) {
    reconstructor.Reconstruct(Scene().pixels, &frame);
    benchmark::DoNotOptimize(frame.points.data());
  }
  state.counters["points"] = static_cast<double>(frame.points.size());
}
BENCHMARK(BM_Reconstruct)->Unit(benchmark::kMicrosecond);

// The baseline: no epipolar pruning, every combination triangulated.
int ReconstructByBruteForce(const facecap::Rig& rig,
                            const std::vector<std::vector<Eigen::Vector2d>>& pixels) {
  const facecap::ReconstructionOptions options;
  const facecap::DepthAxis depth_axis = facecap::DepthAxis::OfCamera(rig.cameras[0]);
  std::vector<std::vector<TriangulationView>> views(3);
  for (int camera = 0; camera < 3; ++camera) {
    for (const Eigen::Vector2d& pixel : pixels[camera]) {
      views[camera].push_back(facecap::MakeTriangulationView(rig.cameras[camera], pixel));
    }
  }
  struct Scored {
    int size;
    double cost;
    std::array<int, 3> detections;
  };
  std::vector<Scored> scored;
  const int n0 = static_cast<int>(pixels[0].size()), n1 = static_cast<int>(pixels[1].size()),
            n2 = static_cast<int>(pixels[2].size());
  for (int a = -1; a < n0; ++a) {
    for (int b = -1; b < n1; ++b) {
      for (int c = -1; c < n2; ++c) {
        std::array<TriangulationView, 3> tuple;
        int size = 0;
        if (a >= 0) tuple[size++] = views[0][a];
        if (b >= 0) tuple[size++] = views[1][b];
        if (c >= 0) tuple[size++] = views[2][c];
        if (size < 2) continue;
        const facecap::TriangulatedPoint point =
            facecap::Triangulate(std::span(tuple.data(), size), options.triangulation);
        if (!point.ok() || point.dropped_view >= 0) continue;
        const double depth = depth_axis.DepthOf(point.point_in_rig);
        if (depth < options.correspondence.depth_range.near_mm ||
            depth > options.correspondence.depth_range.far_mm) {
          continue;
        }
        scored.push_back({size, point.reprojection_rms_px, {a, b, c}});
      }
    }
  }
  std::sort(scored.begin(), scored.end(), [](const Scored& x, const Scored& y) {
    return x.size != y.size ? x.size > y.size : x.cost < y.cost;
  });
  std::vector<std::vector<char>> used = {std::vector<char>(n0), std::vector<char>(n1),
                                         std::vector<char>(n2)};
  int points = 0;
  for (const Scored& candidate : scored) {
    bool free = true;
    for (int camera = 0; camera < 3; ++camera) {
      const int d = candidate.detections[camera];
      free = free && (d < 0 || !used[camera][d]);
    }
    if (!free) continue;
    for (int camera = 0; camera < 3; ++camera) {
      if (candidate.detections[camera] >= 0) used[camera][candidate.detections[camera]] = 1;
    }
    ++points;
  }
  return points;
}

void BM_BruteForceBaseline(benchmark::State& state) {
  int points = 0;
  for (auto _ : state) {
    points = ReconstructByBruteForce(PaperRig(), Scene().pixels);
    benchmark::DoNotOptimize(points);
  }
  state.counters["points"] = points;
}
BENCHMARK(BM_BruteForceBaseline)->Unit(benchmark::kMicrosecond);

// Triangulation of the markers seen by cameras 0 and 1, from their true correspondences.
struct TwoViewData {
  std::vector<std::array<TriangulationView, 2>> views;
  std::vector<cv::Point2d> normalized0, normalized1;
};

const TwoViewData& TwoViews() {
  static const TwoViewData data = [] {
    TwoViewData two;
    const facecap::FacePointsScene& scene = Scene();
    for (size_t marker = 0; marker < scene.markers_in_rig.size(); ++marker) {
      std::array<TriangulationView, 2> views;
      bool seen = true;
      for (int camera = 0; camera < 2; ++camera) {
        const auto& markers = scene.marker_of_detection[camera];
        const auto it = std::find(markers.begin(), markers.end(), static_cast<int>(marker));
        if (it == markers.end()) {
          seen = false;
          break;
        }
        views[camera] = facecap::MakeTriangulationView(PaperRig().cameras[camera],
                                                       scene.pixels[camera][it - markers.begin()]);
      }
      if (!seen) continue;
      two.views.push_back(views);
      two.normalized0.emplace_back(views[0].normalized.x(), views[0].normalized.y());
      two.normalized1.emplace_back(views[1].normalized.x(), views[1].normalized.y());
    }
    return two;
  }();
  return data;
}

void BM_TriangulateTwoViews(benchmark::State& state) {
  const TwoViewData& data = TwoViews();
  for (auto _ : state) {
    for (const auto& views : data.views) {
      benchmark::DoNotOptimize(facecap::Triangulate(views).point_in_rig);
    }
  }
  state.SetItemsProcessed(state.iterations() * data.views.size());
}
BENCHMARK(BM_TriangulateTwoViews);

void BM_TriangulateLinearTwoViews(benchmark::State& state) {
  const TwoViewData& data = TwoViews();
  for (auto _ : state) {
    for (const auto& views : data.views) {
      benchmark::DoNotOptimize(facecap::TriangulateLinear(views));
    }
  }
  state.SetItemsProcessed(state.iterations() * data.views.size());
}
BENCHMARK(BM_TriangulateLinearTwoViews);

// OpenCV's linear triangulation (SVD per point) on the same normalised coordinates.
void BM_OpenCvTriangulatePointsBaseline(benchmark::State& state) {
  const TwoViewData& data = TwoViews();
  cv::Mat projection0, projection1;
  const Eigen::Matrix<double, 3, 4> p0 = PaperRig().cameras[0].cam_from_rig.ToMatrix();
  const Eigen::Matrix<double, 3, 4> p1 = PaperRig().cameras[1].cam_from_rig.ToMatrix();
  cv::Mat(3, 4, CV_64F,
          const_cast<double*>(Eigen::Matrix<double, 3, 4, Eigen::RowMajor>(p0).data()))
      .copyTo(projection0);
  cv::Mat(3, 4, CV_64F,
          const_cast<double*>(Eigen::Matrix<double, 3, 4, Eigen::RowMajor>(p1).data()))
      .copyTo(projection1);
  cv::Mat points4d;
  for (auto _ : state) {
    cv::triangulatePoints(projection0, projection1, data.normalized0, data.normalized1, points4d);
    benchmark::DoNotOptimize(points4d.data);
  }
  state.SetItemsProcessed(state.iterations() * data.views.size());
}
BENCHMARK(BM_OpenCvTriangulatePointsBaseline);

}  // namespace

BENCHMARK_MAIN();
