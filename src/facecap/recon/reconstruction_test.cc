#include "facecap/recon/reconstruction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "facecap/camera/epipolar.h"
#include "facecap/camera/standard_rigs.h"
#include "facecap/recon/face_points_scene.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

using Pixels = std::vector<std::vector<Eigen::Vector2d>>;

// The marker every view of `point` images, or -1 when its views image different markers.
int MarkerOf(const FacePointsScene& scene, const FrameReconstruction& frame,
             const ReconstructedPoint& point) {
  int marker = -2;
  for (const ViewRef& view : frame.ViewsOf(point)) {
    const int imaged = scene.marker_of_detection[view.camera][view.detection];
    if (marker == -2) marker = imaged;
    if (imaged != marker) return -1;
  }
  return marker;
}

// Detections of `marker`, as (camera, detection).
std::set<std::pair<int, int>> DetectionsOf(const FacePointsScene& scene, int marker) {
  std::set<std::pair<int, int>> detections;
  for (size_t camera = 0; camera < scene.marker_of_detection.size(); ++camera) {
    for (size_t d = 0; d < scene.marker_of_detection[camera].size(); ++d) {
      if (scene.marker_of_detection[camera][d] == marker) detections.insert({camera, d});
    }
  }
  return detections;
}

std::set<std::pair<int, int>> ViewSet(const FrameReconstruction& frame,
                                      const ReconstructedPoint& point) {
  std::set<std::pair<int, int>> views;
  for (const ViewRef& view : frame.ViewsOf(point)) views.insert({view.camera, view.detection});
  return views;
}

struct NamedRig {
  std::string name;
  Rig rig;
};

std::vector<NamedRig> TestRigs() {
  return {{"paper", MakePaperRig()},
          {"arc2", MakeArcRig(2)},
          {"arc3", MakeArcRig(3)},
          {"arc4", MakeArcRig(4)},
          {"arc6", MakeArcRig(6)}};
}

TEST(Reconstruction, RecoversEveryMarkerExactlyWithoutNoise) {
  for (const NamedRig& named : TestRigs()) {
    SCOPED_TRACE(named.name);
    for (unsigned seed = 1; seed <= 5; ++seed) {
      FacePointsSceneOptions scene_options;
      scene_options.seed = seed;
      // Every marker in every camera that sees it: no two-view marker can pair up with another
      // one that shares its epipolar line (WithNoise... covers those).
      scene_options.occluded_fraction = 0;
      const FacePointsScene scene = MakeFacePointsScene(named.rig, scene_options);
      Reconstructor reconstructor(named.rig);
      const FrameReconstruction frame = reconstructor.Reconstruct(scene.pixels);
      ASSERT_EQ(frame.points.size(), scene.markers_in_rig.size()) << "seed " << seed;
      std::set<int> markers_found;
      for (const ReconstructedPoint& point : frame.points) {
        const int marker = MarkerOf(scene, frame, point);
        ASSERT_GE(marker, 0) << "a point mixes the detections of different markers";
        EXPECT_EQ(ViewSet(frame, point), DetectionsOf(scene, marker));
        EXPECT_LT((point.position_in_rig - scene.markers_in_rig[marker]).norm(), 1e-6);
        EXPECT_LT(point.reprojection_rms_px, 1e-6);
        markers_found.insert(marker);
      }
      EXPECT_EQ(markers_found.size(), scene.markers_in_rig.size());
      EXPECT_EQ(frame.counts.dropped_detections, 0);
    }
  }
}

// Pixels of `points` in every camera of `rig`, in order (no shuffling: detection k of a camera
// images point k when every camera sees every point).
Pixels Project(const Rig& rig, const std::vector<Eigen::Vector3d>& points_in_rig) {
  Pixels pixels(rig.size());
  for (int camera = 0; camera < rig.size(); ++camera) {
    for (const Eigen::Vector3d& point : points_in_rig) {
      pixels[camera].push_back(*rig.cameras[camera].Project(point));
    }
  }
  return pixels;
}

Rig FirstCameras(const Rig& rig, int count) {
  Rig subset;
  subset.cameras.assign(rig.cameras.begin(), rig.cameras.begin() + count);
  return subset;
}

TEST(Reconstruction, TwoMarkersOnOneEpipolarLineAreResolvedByTheThirdCamera) {
  const Rig rig = MakePaperRig();
  const Eigen::Vector3d c0 = rig.cameras[0].CenterInRig(), c1 = rig.cameras[1].CenterInRig();
  const Eigen::Vector3d first = StandardRigTargetInRig(rig);
  // In the epipolar plane of cameras 0 and 1 through the first marker, 60 mm to the side.
  const Eigen::Vector3d second = first + 60 * (c1 - c0).normalized() + 0.05 * (first - c0);
  const Pixels pixels = Project(rig, {first, second});

  // Cameras 0 and 1 alone cannot tell the two apart: each detection is consistent with both.
  CorrespondenceSearch pair_search(FirstCameras(rig, 2), {});
  pair_search.SetDetections(std::vector(pixels.begin(), pixels.begin() + 2));
  ASSERT_EQ(pair_search.CountAmbiguousNodes(), 4);

  Reconstructor reconstructor(rig);
  const FrameReconstruction frame = reconstructor.Reconstruct(pixels);
  ASSERT_EQ(frame.points.size(), 2u);
  EXPECT_EQ(frame.counts.ambiguous_detections, 4);
  EXPECT_EQ(frame.counts.resolved_by_cost, 0);  // Camera 2 decided, not the cost.
  for (const ReconstructedPoint& point : frame.points) {
    ASSERT_EQ(point.view_count, 3);
    const int marker = frame.ViewsOf(point)[0].detection;
    for (const ViewRef& view : frame.ViewsOf(point)) EXPECT_EQ(view.detection, marker);
    EXPECT_LT((point.position_in_rig - (marker == 0 ? first : second)).norm(), 1e-6);
  }
}

TEST(Reconstruction, TwoCandidatesNearOneSegmentAreDecidedByReprojectionError) {
  const Rig rig = FirstCameras(MakePaperRig(), 2);
  const Eigen::Vector3d marker = StandardRigTargetInRig(rig);
  Pixels pixels = Project(rig, {marker});
  // A second blob in camera 1, 0.6 of the tolerance off the marker's image across its epipolar
  // line: within the tolerance of the segment, so camera 0's detection has two consistent
  // partners.
  const double tolerance_px = CorrespondenceOptions().epipolar_tolerance_px;
  const EpipolarSegment segment = EpipolarSegmentOfPixel(rig, 0, pixels[0][0], 1, {});
  const Eigen::Vector2d along = (segment.end - segment.start).normalized();
  const Eigen::Vector2d across(-along.y(), along.x());
  pixels[1].insert(pixels[1].begin(), pixels[1][0] + 0.6 * tolerance_px * across);
  ASSERT_GT(DistanceToSegmentPx(segment, rig.cameras[1], pixels[1][0]), 0.5 * tolerance_px);

  Reconstructor reconstructor(rig);
  const FrameReconstruction frame = reconstructor.Reconstruct(pixels);
  ASSERT_EQ(frame.points.size(), 1u);
  EXPECT_EQ(ViewSet(frame, frame.points[0]), (std::set<std::pair<int, int>>{{0, 0}, {1, 1}}));
  EXPECT_LT((frame.points[0].position_in_rig - marker).norm(), 1e-6);
  EXPECT_EQ(frame.counts.ambiguous_detections, 1);
  EXPECT_EQ(frame.counts.resolved_by_cost, 1);
  EXPECT_EQ(frame.counts.dropped_detections, 1);
  EXPECT_EQ(frame.counts.single_view_detections, 0);
}

TEST(Reconstruction, MarkerSeenByTwoCamerasIsAPairAndOneSeenByOneIsDropped) {
  const Rig rig = MakePaperRig();
  const Eigen::Vector3d target = StandardRigTargetInRig(rig);
  const std::vector<Eigen::Vector3d> markers = {target, target + Eigen::Vector3d(40, 30, -20),
                                                target + Eigen::Vector3d(-50, -40, 10)};
  Pixels pixels = Project(rig, markers);
  pixels[1].erase(pixels[1].begin() + 1);  // Marker 1: cameras 0 and 2 only.
  pixels[0].erase(pixels[0].begin() + 2);  // Marker 2: camera 1 only.
  pixels[2].erase(pixels[2].begin() + 2);

  Reconstructor reconstructor(rig);
  const FrameReconstruction frame = reconstructor.Reconstruct(pixels);
  ASSERT_EQ(frame.points.size(), 2u);
  std::map<int, std::set<std::pair<int, int>>> views_by_size;
  for (const ReconstructedPoint& point : frame.points) {
    views_by_size[point.view_count] = ViewSet(frame, point);
    const Eigen::Vector3d& truth = point.view_count == 3 ? markers[0] : markers[1];
    EXPECT_LT((point.position_in_rig - truth).norm(), 1e-6);
  }
  EXPECT_EQ(views_by_size[3], (std::set<std::pair<int, int>>{{0, 0}, {1, 0}, {2, 0}}));
  EXPECT_EQ(views_by_size[2], (std::set<std::pair<int, int>>{{0, 1}, {2, 1}}));
  EXPECT_EQ(frame.counts.dropped_detections, 1);
}

TEST(Reconstruction, SpuriousBlobInOneViewIsRejectedByTheRetryWithoutTheWorstView) {
  const Rig rig = MakePaperRig();
  const Eigen::Vector3d marker = StandardRigTargetInRig(rig) + Eigen::Vector3d(10, -20, 5);
  Pixels pixels = Project(rig, {marker});
  // Camera 2 does not see the marker, but has a blob 2.5 px from where the marker would be, on a
  // side where it lies within the tolerance of both other detections' segments: the triple is
  // pairwise consistent, yet reprojects badly. The tolerances of a rig calibrated less well
  // (2 px, 1 px), wide enough for such a blob to pass the pairwise test.
  ReconstructionOptions options;
  options.correspondence.epipolar_tolerance_px = 2.0;
  options.triangulation.max_reprojection_px = 1.0;
  const Eigen::Vector2d image_in_2 = pixels[2][0];
  const EpipolarSegment segment_of_0 = EpipolarSegmentOfPixel(rig, 0, pixels[0][0], 2, {});
  const EpipolarSegment segment_of_1 = EpipolarSegmentOfPixel(rig, 1, pixels[1][0], 2, {});
  std::optional<Eigen::Vector2d> blob;
  for (int step = 0; step < 360 && !blob; step += 5) {
    const double angle = step * M_PI / 180;
    const Eigen::Vector2d candidate =
        image_in_2 + 2.5 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    if (DistanceToSegmentPx(segment_of_0, rig.cameras[2], candidate) < 1.8 &&
        DistanceToSegmentPx(segment_of_1, rig.cameras[2], candidate) < 1.8) {
      blob = candidate;
    }
  }
  ASSERT_TRUE(blob.has_value());
  pixels[2][0] = *blob;
  std::vector<TriangulationView> views;
  for (int camera = 0; camera < 3; ++camera) {
    views.push_back(MakeTriangulationView(rig.cameras[camera], pixels[camera][0]));
  }
  TriangulationOptions no_retry = options.triangulation;
  no_retry.retry_without_worst_view = false;
  ASSERT_EQ(Triangulate(views, no_retry).status, TriangulationStatus::kReprojectionTooLarge);

  Reconstructor reconstructor(rig, options);
  const FrameReconstruction frame = reconstructor.Reconstruct(pixels);
  ASSERT_EQ(frame.points.size(), 1u);
  EXPECT_EQ(ViewSet(frame, frame.points[0]), (std::set<std::pair<int, int>>{{0, 0}, {1, 0}}));
  EXPECT_LT((frame.points[0].position_in_rig - marker).norm(), 1e-6);
  EXPECT_EQ(frame.counts.retried_without_worst_view, 1);
  EXPECT_EQ(frame.counts.dropped_detections, 1);
}

// Two markers whose images merge in camera 2 (one partly behind the other) give there one blob
// off the marker's image along camera 0's epipolar line: consistent with camera 0's detection,
// not with camera 1's. The pair it makes with camera 0 reprojects exactly, at the wrong depth;
// the triple of all three views, triangulated although one pairwise test failed, fits within
// the reprojection limit and wins as the larger tuple.
TEST(Reconstruction, TripleFailingOnePairwiseTestIsTriangulatedAndBeatsTheWrongPair) {
  const Rig rig = MakePaperRig();
  const Eigen::Vector3d marker = StandardRigTargetInRig(rig) + Eigen::Vector3d(-15, 10, 5);
  Pixels pixels = Project(rig, {marker});
  const ReconstructionOptions options;
  const EpipolarSegment segment_of_0 = EpipolarSegmentOfPixel(rig, 0, pixels[0][0], 2, {});
  const EpipolarSegment segment_of_1 = EpipolarSegmentOfPixel(rig, 1, pixels[1][0], 2, {});
  const Eigen::Vector2d along = (segment_of_0.end - segment_of_0.start).normalized();
  std::optional<Eigen::Vector2d> blob;
  for (double shift = 0.5; shift < 4 && !blob; shift += 0.05) {
    const Eigen::Vector2d candidate = pixels[2][0] + shift * along;
    if (DistanceToSegmentPx(segment_of_1, rig.cameras[2], candidate) <
        1.2 * options.correspondence.epipolar_tolerance_px)
      continue;
    std::vector<TriangulationView> views;
    for (int camera = 0; camera < 2; ++camera)
      views.push_back(MakeTriangulationView(rig.cameras[camera], pixels[camera][0]));
    views.push_back(MakeTriangulationView(rig.cameras[2], candidate));
    if (Triangulate(views, options.triangulation).ok() &&
        Triangulate(views, options.triangulation).dropped_view < 0)
      blob = candidate;
  }
  ASSERT_TRUE(blob.has_value());
  ASSERT_LT(DistanceToSegmentPx(segment_of_0, rig.cameras[2], *blob), 0.01);
  pixels[2][0] = *blob;
  const Eigen::Vector3d wrong_pair =
      Triangulate(
          std::vector<TriangulationView>{MakeTriangulationView(rig.cameras[0], pixels[0][0]),
                                         MakeTriangulationView(rig.cameras[2], *blob)},
          options.triangulation)
          .point_in_rig;

  Reconstructor reconstructor(rig, options);
  const FrameReconstruction frame = reconstructor.Reconstruct(pixels);
  ASSERT_EQ(frame.points.size(), 1u);
  EXPECT_EQ(ViewSet(frame, frame.points[0]),
            (std::set<std::pair<int, int>>{{0, 0}, {1, 0}, {2, 0}}));
  EXPECT_LT((frame.points[0].position_in_rig - marker).norm(), 0.5 * (wrong_pair - marker).norm());
}

TEST(Reconstruction, DetectionsThatAgreeOnlyOutsideTheDepthRangeAreRejected) {
  const Rig rig = MakePaperRig();
  const Eigen::Vector3d target = StandardRigTargetInRig(rig);
  const Eigen::Vector3d too_far = target * (1800.0 / target.z());
  const Eigen::Vector3d too_near = target * (330.0 / target.z()) + Eigen::Vector3d(0, 10, 0);
  const Pixels pixels = Project(rig, {too_far, too_near});

  Reconstructor reconstructor(rig);
  const FrameReconstruction frame = reconstructor.Reconstruct(pixels);
  EXPECT_TRUE(frame.points.empty());
  EXPECT_EQ(frame.counts.dropped_detections, 6);

  // The same detections with a range that holds both: both are found.
  ReconstructionOptions wide;
  wide.correspondence.depth_range = {300, 2000};
  Reconstructor wide_reconstructor(rig, wide);
  EXPECT_EQ(wide_reconstructor.Reconstruct(pixels).points.size(), 2u);
}

// With pixel noise, against the same triangulation given the true correspondences.
// The tolerances follow the noise as a user would set them for their centroids' error: the
// defaults at 0.1 and 0.2 px, 2 px and 1 px at 0.3 px.
TEST(Reconstruction, WithNoiseMatchesTriangulatingTheTrueCorrespondences) {
  const Rig rig = MakePaperRig();
  for (const double noise_px : {0.1, 0.2, 0.3}) {
    SCOPED_TRACE(noise_px);
    ReconstructionOptions options;
    options.correspondence.epipolar_tolerance_px = std::max(1.0, 6.7 * noise_px);
    options.triangulation.max_reprojection_px = std::max(0.75, 3.34 * noise_px);
    Reconstructor reconstructor(rig, options);
    int markers = 0, found = 0, wrong = 0, wrong_with_three_views = 0;
    double ours_squared = 0, truth_squared = 0;
    int ours_count = 0, truth_count = 0;
    FrameReconstruction frame;
    for (unsigned seed = 1; seed <= 100; ++seed) {
      FacePointsSceneOptions scene_options;
      scene_options.seed = seed;
      scene_options.noise_px = noise_px;
      const FacePointsScene scene = MakeFacePointsScene(rig, scene_options);
      reconstructor.Reconstruct(scene.pixels, &frame);
      markers += static_cast<int>(scene.markers_in_rig.size());
      for (const ReconstructedPoint& point : frame.points) {
        const int marker = MarkerOf(scene, frame, point);
        if (marker < 0) {
          ++wrong;
          wrong_with_three_views += point.view_count >= 3;
          continue;
        }
        ++found;
        ours_squared += (point.position_in_rig - scene.markers_in_rig[marker]).squaredNorm();
        ++ours_count;
      }
      for (int marker = 0; marker < static_cast<int>(scene.markers_in_rig.size()); ++marker) {
        std::vector<TriangulationView> views;
        for (const auto& [camera, detection] : DetectionsOf(scene, marker)) {
          views.push_back(
              MakeTriangulationView(rig.cameras[camera], scene.pixels[camera][detection]));
        }
        const TriangulatedPoint point = Triangulate(views, options.triangulation);
        if (!point.ok()) continue;
        truth_squared += (point.point_in_rig - scene.markers_in_rig[marker]).squaredNorm();
        ++truth_count;
      }
    }
    const double ours_rms = std::sqrt(ours_squared / ours_count);
    const double truth_rms = std::sqrt(truth_squared / truth_count);
    std::printf(
        "noise %.1f px: %d markers, %d found, %d wrong (%.3f%%), 3-D RMS %.4f mm vs "
        "%.4f mm with the true correspondences (ratio %.4f)\n",
        noise_px, markers, found, wrong, 100.0 * wrong / markers, ours_rms, truth_rms,
        ours_rms / truth_rms);
    // A fifth of the markers are seen by two cameras only; two of those on one epipolar line
    // (within the noise) cannot be told apart, and the cheaper pairing may be wrong. Where a
    // third camera sees the marker, correspondences are right but for 0.1%.
    std::printf("  wrong points with >= 3 views: %d\n", wrong_with_three_views);
    // Found: 5934, 5883 and 5818 of 6000 at 0.1, 0.2 and 0.3 px (5820 at 0.3 px before triples
    // failing one pairwise test were triangulated too: one of those took a detection of a
    // marker that two cameras see).
    EXPECT_GE(found, 0.965 * markers);
    EXPECT_LE(wrong, 0.025 * markers);
    EXPECT_LE(wrong_with_three_views, 0.001 * markers);
    EXPECT_LE(ours_rms, 1.05 * truth_rms);
  }
}

TEST(Reconstruction, APairFarFromEveryOtherPointIsDropped) {
  const Rig rig = MakePaperRig();
  FacePointsSceneOptions scene_options;
  scene_options.occluded_fraction = 0;
  FacePointsScene scene = MakeFacePointsScene(rig, scene_options);
  // Two markers each seen by camera 0 or 1 alone and on each other's epipolar lines
  // triangulate where neither is: here, 250 mm in front of the face towards camera 0, imaged by
  // cameras 0 and 1 only.
  const Eigen::Vector3d target = StandardRigTargetInRig(rig);
  const Eigen::Vector3d ghost = target + 250 * (rig.cameras[0].CenterInRig() - target).normalized();
  // And a marker near the face that only cameras 0 and 1 see: a pair that is not isolated.
  const Eigen::Vector3d pair_marker = scene.markers_in_rig[0] + Eigen::Vector3d(0, 0, -8);
  double ghost_to_face = 1e9;
  for (const Eigen::Vector3d& marker : scene.markers_in_rig) {
    ghost_to_face = std::min(ghost_to_face, (marker - ghost).norm());
  }
  ASSERT_GT(ghost_to_face, ReconstructionOptions().max_pair_isolation_mm);
  const int pair_marker_id = static_cast<int>(scene.markers_in_rig.size());
  for (int camera : {0, 1}) {
    for (const auto& [point, id] : {std::pair{ghost, -1}, std::pair{pair_marker, pair_marker_id}}) {
      const std::optional<Eigen::Vector2d> pixel = rig.cameras[camera].Project(point);
      ASSERT_TRUE(pixel.has_value());
      scene.pixels[camera].push_back(*pixel);
      scene.marker_of_detection[camera].push_back(id);
    }
  }
  const auto point_near = [](const FrameReconstruction& frame, const Eigen::Vector3d& where) {
    return std::any_of(frame.points.begin(), frame.points.end(), [&](const ReconstructedPoint& p) {
      return (p.position_in_rig - where).norm() < 1e-6;
    });
  };

  Reconstructor reconstructor(rig);
  const FrameReconstruction frame = reconstructor.Reconstruct(scene.pixels);
  EXPECT_EQ(frame.points.size(), scene.markers_in_rig.size() + 1);
  EXPECT_FALSE(point_near(frame, ghost));
  EXPECT_TRUE(point_near(frame, pair_marker));
  EXPECT_EQ(frame.counts.isolated_pairs, 1);
  EXPECT_EQ(frame.counts.dropped_detections, 2);  // The ghost's two detections are free again.
  // The points left keep their own views: each images one marker.
  for (const ReconstructedPoint& point : frame.points) EXPECT_GE(MarkerOf(scene, frame, point), 0);

  // Turned off, or in a frame of fewer points than asked (a fast turn's peak), the pair stays.
  ReconstructionOptions off;
  off.max_pair_isolation_mm = 0;
  EXPECT_TRUE(point_near(Reconstructor(rig, off).Reconstruct(scene.pixels), ghost));
  ReconstructionOptions sparse;
  sparse.min_points_for_isolation = static_cast<int>(scene.markers_in_rig.size()) + 3;
  const FrameReconstruction sparse_frame = Reconstructor(rig, sparse).Reconstruct(scene.pixels);
  EXPECT_TRUE(point_near(sparse_frame, ghost));
  EXPECT_EQ(sparse_frame.counts.isolated_pairs, 0);
}

TEST(Reconstruction, RejectsMalformedInput) {
  const Rig rig = MakePaperRig();
  Reconstructor reconstructor(rig);
  EXPECT_THROW(reconstructor.Reconstruct(Pixels(2)), Error);
  Pixels pixels(3);
  pixels[1].emplace_back(NAN, 10);
  try {
    reconstructor.Reconstruct(pixels);
    FAIL() << "a non-finite pixel must be refused";
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kBadInput);
    EXPECT_NE(error.where().find("cam1"), std::string::npos);
  }
  ReconstructionOptions options;
  options.correspondence.epipolar_tolerance_px = 0;
  EXPECT_THROW(Reconstructor(rig, options), Error);
  options = {};
  options.correspondence.depth_range = {900, 800};
  EXPECT_THROW(Reconstructor(rig, options), Error);
  options = {};
  options.triangulation.max_reprojection_px = -1;
  EXPECT_THROW(Reconstructor(rig, options), Error);
  options = {};
  options.max_pair_isolation_mm = -1;
  EXPECT_THROW(Reconstructor(rig, options), Error);
  options = {};
  options.min_points_for_isolation = 1;
  EXPECT_THROW(Reconstructor(rig, options), Error);
  EXPECT_THROW(Reconstructor(FirstCameras(rig, 1)), Error);
}

}  // namespace
}  // namespace facecap
