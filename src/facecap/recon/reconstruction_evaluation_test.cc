#include "facecap/recon/reconstruction_evaluation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <random>

#include "facecap/camera/rig_io.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/detect/synthetic_markers.h"
#include "facecap/io/csv.h"
#include "facecap/io/take_folder.h"
#include "facecap/recon/face_points_scene.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

namespace fs = std::filesystem;

// Markers 20 mm apart so that no two discs of one image touch: the detector then finds every
// marker a camera sees, and the figures have exact expected values.
FacePointsSceneOptions SceneOptions(unsigned seed) {
  FacePointsSceneOptions options;
  options.marker_count = 40;
  options.min_spacing_mm = 20;
  options.seed = seed;
  return options;
}

// The truth of a scene: every marker where it projects, visible where the scene sees it.
FrameMarkerTruth TruthOf(const Rig& rig, const FacePointsScene& scene) {
  const int markers = static_cast<int>(scene.markers_in_rig.size());
  FrameMarkerTruth truth;
  truth.markers_in_rig = scene.markers_in_rig;
  truth.visible.assign(rig.size(), std::vector<char>(markers, 0));
  truth.visible_fraction.assign(rig.size(), std::vector<double>(markers, 0.0));
  // The scenes' discs are drawn round in every view: face on.
  truth.view_angle_deg.assign(rig.size(), std::vector<double>(markers, 0.0));
  truth.centre_px.assign(rig.size(), std::vector<Eigen::Vector2d>(markers));
  for (int camera = 0; camera < rig.size(); ++camera) {
    for (int m = 0; m < markers; ++m) {
      truth.centre_px[camera][m] = *rig.cameras[camera].Project(scene.markers_in_rig[m]);
    }
    for (const int m : scene.marker_of_detection[camera]) {
      truth.visible[camera][m] = 1;
      truth.visible_fraction[camera][m] = 1.0;
    }
  }
  return truth;
}

TEST(ReconstructionEvaluationTest, CountsWrongCorrespondencesFalsePointsAndMissingMarkers) {
  const Rig rig = MakePaperRig();
  const FacePointsScene scene = MakeFacePointsScene(rig, SceneOptions(3));
  const FrameMarkerTruth truth = TruthOf(rig, scene);
  Reconstructor reconstructor(rig);
  FrameReconstruction frame = reconstructor.Reconstruct(scene.pixels);
  const int markers = static_cast<int>(scene.markers_in_rig.size());

  const ReconstructionEvaluation exact =
      EvaluateFrameReconstruction(rig, scene.pixels, frame, truth, {}, {});
  EXPECT_EQ(exact.markers_in_two_views, markers);
  EXPECT_EQ(exact.markers_reconstructed, markers);
  EXPECT_EQ(exact.wrong_correspondences, 0);
  EXPECT_EQ(exact.false_points, 0);
  EXPECT_EQ(exact.spurious_detections, 0);
  EXPECT_LT(exact.RmsErrorMm(), 1e-6);
  EXPECT_LT(exact.ReferenceRmsErrorMm(), 1e-6);

  // Two points trade their camera-0 views: both become wrong correspondences (their positions
  // are left as they were, so they still match their markers).
  int swapped[2] = {-1, -1};
  for (int p = 0, found = 0; p < static_cast<int>(frame.points.size()) && found < 2; ++p) {
    if (frame.ViewsOf(frame.points[p])[0].camera == 0) swapped[found++] = p;
  }
  ASSERT_GE(swapped[1], 0);
  std::swap(frame.views[frame.points[swapped[0]].first_view].detection,
            frame.views[frame.points[swapped[1]].first_view].detection);
  // One marker's point removed, and a point far from every marker (on some marker's views).
  int removed = 0;
  while (removed == swapped[0] || removed == swapped[1]) ++removed;
  frame.points.erase(frame.points.begin() + removed);
  frame.points.push_back({Eigen::Vector3d(0, 0, 2000), 0.1, frame.points.back().first_view,
                          frame.points.back().view_count});
  const ReconstructionEvaluation corrupted =
      EvaluateFrameReconstruction(rig, scene.pixels, frame, truth, {}, {});
  EXPECT_EQ(corrupted.wrong_correspondences, 2);
  EXPECT_EQ(corrupted.false_points, 1);
  EXPECT_EQ(corrupted.markers_reconstructed, markers - 1);
  EXPECT_NEAR(corrupted.ReconstructedFraction(), (markers - 1.0) / markers, 1e-12);
}

TEST(ReconstructionEvaluationTest, CountsMarkersPerBandOfSecondViewAngle) {
  const Rig rig = MakePaperRig();
  const FacePointsScene scene = MakeFacePointsScene(rig, SceneOptions(5));
  FrameMarkerTruth truth = TruthOf(rig, scene);
  const int markers = static_cast<int>(scene.markers_in_rig.size());
  // Angles spread over 0-80 deg, a different order per camera.
  truth.view_angle_deg.assign(rig.size(), std::vector<double>(markers));
  for (int camera = 0; camera < rig.size(); ++camera) {
    for (int m = 0; m < markers; ++m) truth.view_angle_deg[camera][m] = (m * 7 + camera * 29) % 81;
  }
  Reconstructor reconstructor(rig);
  FrameReconstruction frame = reconstructor.Reconstruct(scene.pixels);
  // One marker's point removed: that marker's band loses one reconstructed.
  const std::span<const ViewRef> removed_views = frame.ViewsOf(frame.points.front());
  const int removed_marker =
      scene.marker_of_detection[removed_views[0].camera][removed_views[0].detection];
  frame.points.erase(frame.points.begin());
  const ReconstructionEvaluation result =
      EvaluateFrameReconstruction(rig, scene.pixels, frame, truth, {}, {});

  // The bands by sorting each marker's angles over the cameras that see it.
  std::array<int64_t, kViewAngleBands> in_two{}, reconstructed{};
  for (int m = 0; m < markers; ++m) {
    std::vector<double> angles;
    for (int camera = 0; camera < rig.size(); ++camera) {
      if (truth.visible[camera][m]) angles.push_back(truth.view_angle_deg[camera][m]);
    }
    if (angles.size() < 2) continue;
    std::sort(angles.begin(), angles.end());
    const int band = angles[1] < 45 ? 0 : angles[1] < 60 ? 1 : 2;
    ++in_two[band];
    reconstructed[band] += m == removed_marker ? 0 : 1;
  }
  EXPECT_EQ(result.markers_in_two_views_by_angle, in_two);
  EXPECT_EQ(result.markers_reconstructed_by_angle, reconstructed);
  for (int band = 0; band < kViewAngleBands; ++band) {
    EXPECT_GT(in_two[band], 0) << "band " << band << " holds no marker: the test shows nothing";
    EXPECT_DOUBLE_EQ(result.ReconstructedFractionInBand(band),
                     static_cast<double>(reconstructed[band]) / in_two[band]);
  }
}

struct WrittenTake {
  fs::path folder;
  int markers_in_two_views = 0;
};

// A take folder as `facecap simulate` writes it (rig.yaml, image folders, truth/markers.csv and
// truth/visibility.csv), rendered from face-points scenes, one per frame; `spurious_per_image`
// extra blobs that image no marker. Discs that would touch another in an image (a side camera
// sees the surface slanted) are left out of it and are not visible there, as markers hidden by
// each other would be.
WrittenTake WriteTake(const Rig& rig, const std::string& name, int frames, int spurious_per_image) {
  constexpr double kDiscRadiusPx = 4.0;
  constexpr double kMinDiscDistancePx = 14.0;
  WrittenTake written;
  const fs::path take = fs::temp_directory_path() / ("facecap_recon_evaluation_" + name);
  fs::remove_all(take);
  fs::create_directories(take / "truth");
  WriteRig(rig, take / "rig.yaml");
  CsvWriter markers_csv(take / "truth" / "markers.csv",
                        {"frame", "time_s", "marker", "x_mm", "y_mm", "z_mm"});
  CsvWriter visibility_csv(take / "truth" / "visibility.csv",
                           {"frame", "camera", "marker", "visible", "visible_fraction", "u_px",
                            "v_px", "view_angle_deg"});
  std::vector<std::unique_ptr<FrameSink>> sinks;
  for (int camera = 0; camera < rig.size(); ++camera) {
    const Camera& c = rig.cameras[camera];
    sinks.push_back(OpenTakeFrameSink(take, camera, FrameFormat::kImages,
                                      cv::Size(c.image_width, c.image_height), 30));
  }
  std::mt19937 rng(7);
  for (int frame = 0; frame < frames; ++frame) {
    const FacePointsScene scene = MakeFacePointsScene(rig, SceneOptions(frame + 11));
    FrameMarkerTruth truth = TruthOf(rig, scene);
    std::vector<std::vector<Eigen::Vector2d>> drawn(rig.size());
    for (int camera = 0; camera < rig.size(); ++camera) {
      const std::vector<Eigen::Vector2d>& pixels = scene.pixels[camera];
      for (size_t d = 0; d < pixels.size(); ++d) {
        bool apart = true;
        for (size_t other = 0; other < pixels.size(); ++other) {
          apart = apart && (other == d || (pixels[other] - pixels[d]).norm() >= kMinDiscDistancePx);
        }
        const int marker = scene.marker_of_detection[camera][d];
        truth.visible[camera][marker] = apart;
        truth.visible_fraction[camera][marker] = apart ? 1.0 : 0.0;
        if (apart) drawn[camera].push_back(pixels[d]);
      }
    }
    for (size_t m = 0; m < scene.markers_in_rig.size(); ++m) {
      int views = 0;
      for (int camera = 0; camera < rig.size(); ++camera) views += truth.visible[camera][m];
      written.markers_in_two_views += views >= 2;
    }
    for (size_t m = 0; m < scene.markers_in_rig.size(); ++m) {
      const Eigen::Vector3d& p = scene.markers_in_rig[m];
      markers_csv.AddRow({frame, frame / 30.0, "m" + std::to_string(m), p.x(), p.y(), p.z()});
      for (int camera = 0; camera < rig.size(); ++camera) {
        visibility_csv.AddRow({frame, camera, "m" + std::to_string(m),
                               static_cast<bool>(truth.visible[camera][m]),
                               truth.visible_fraction[camera][m], truth.centre_px[camera][m].x(),
                               truth.centre_px[camera][m].y(), truth.view_angle_deg[camera][m]});
      }
    }
    for (int camera = 0; camera < rig.size(); ++camera) {
      std::vector<SyntheticMarker> discs;
      for (const Eigen::Vector2d& pixel : drawn[camera]) {
        discs.push_back({pixel.x(), pixel.y(), kDiscRadiusPx, 1.0, 0.0, 100});
      }
      // Spurious blobs (a highlight, a stray reflection) away from every marker's disc.
      std::uniform_real_distribution<double> x(20, 620), y(20, 460);
      for (int added = 0; added < spurious_per_image;) {
        const Eigen::Vector2d blob(x(rng), y(rng));
        bool clear = true;
        for (const Eigen::Vector2d& pixel : scene.pixels[camera]) {
          clear = clear && (pixel - blob).norm() > 16;
        }
        if (!clear) continue;
        discs.push_back({blob.x(), blob.y(), 3.5, 1.0, 0.0, 90});
        ++added;
      }
      SyntheticImageOptions image;
      image.seed = static_cast<uint32_t>(frame * 10 + camera + 1);
      sinks[camera]->Write(RenderSyntheticMarkers(image, discs));
    }
  }
  for (const auto& sink : sinks) sink->Close();
  markers_csv.Close();
  visibility_csv.Close();
  written.folder = take;
  return written;
}

TEST(ReconstructionEvaluationTest, ShortTakeMeetsTheIssueFigures) {
  const Rig rig = MakePaperRig();
  const WrittenTake take = WriteTake(rig, "clean", 3, 0);
  const ReconstructionEvaluation result = EvaluateReconstructionOnTake(take.folder);
  EXPECT_EQ(result.frames, 3);
  EXPECT_EQ(result.markers_in_two_views, take.markers_in_two_views);
  EXPECT_GT(take.markers_in_two_views, 3 * 30);
  EXPECT_EQ(result.spurious_detections, 0);
  EXPECT_GE(result.ReconstructedFraction(), 0.999);
  EXPECT_LE(result.WrongCorrespondenceFraction(), 0.001);
  EXPECT_EQ(result.false_points, 0);
  // Centroids of anti-aliased, noisy discs: a few hundredths of a pixel, so well below a
  // millimetre in 3-D; and no worse than the true correspondences give.
  EXPECT_LT(result.RmsErrorMm(), 0.3);
  EXPECT_GT(result.ReferenceRmsErrorMm(), 0);
  EXPECT_LE(result.RmsRatio(), 1.05);
}

TEST(ReconstructionEvaluationTest, SpuriousBlobsMakeFewFalsePoints) {
  const Rig rig = MakePaperRig();
  const WrittenTake take = WriteTake(rig, "spurious", 3, 4);
  const ReconstructionEvaluation result = EvaluateReconstructionOnTake(take.folder);
  EXPECT_EQ(result.markers_in_two_views, take.markers_in_two_views);
  EXPECT_EQ(result.spurious_detections, 3 * 3 * 4);
  EXPECT_GE(result.ReconstructedFraction(), 0.999);
  EXPECT_LE(result.FalsePointsPerFrame(), 1.0);
  EXPECT_LE(result.RmsRatio(), 1.05);
}

TEST(ReconstructionEvaluationTest, TruthMissingAMarkerIsBadInput) {
  const fs::path take = fs::temp_directory_path() / "facecap_recon_evaluation_bad_truth";
  fs::remove_all(take);
  fs::create_directories(take / "truth");
  {
    CsvWriter markers(take / "truth" / "markers.csv",
                      {"frame", "time_s", "marker", "x_mm", "y_mm", "z_mm"});
    markers.AddRow({0, 0.0, "a", 0.0, 0.0, 800.0});
    markers.AddRow({0, 0.0, "b", 10.0, 0.0, 800.0});
    markers.AddRow({1, 0.1, "a", 0.0, 0.0, 800.0});
    markers.Close();
  }
  try {
    ReadTakeMarkerTruth(take, 3);
    FAIL() << "expected a facecap::Error";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    EXPECT_NE(std::string(error.what()).find("marker 'b'"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace facecap
