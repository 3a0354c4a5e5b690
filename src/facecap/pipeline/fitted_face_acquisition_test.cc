#include "facecap/pipeline/fitted_face_acquisition.h"

#include <gtest/gtest.h>

#include <vector>

namespace facecap {
namespace {

// Six markers 20 mm apart on a line in the face frame, the face turned and moved in the rig;
// every fitted displacement 1 mm along z. Marker 0 is tracked, 1-5 are missing.
struct Scene {
  std::vector<Eigen::Vector3d> neutral_in_face;
  Eigen::VectorXd fitted = Eigen::VectorXd::Zero(18);
  std::vector<double> standard_error = std::vector<double>(6, 1.0);
  TrackedFrame tracked;
  std::vector<Eigen::Vector3d> points_in_rig;

  Scene() {
    for (int m = 0; m < 6; ++m) {
      neutral_in_face.emplace_back(20.0 * m, 0, 0);
      fitted[3 * m + 2] = 1.0;
    }
    tracked.labelled = true;
    tracked.rig_from_face =
        Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.4, 0.2), Eigen::Vector3d(5, -8, 700));
    tracked.markers.resize(6);
    tracked.markers[0].state = TrackedMarkerState::kMeasured;
    tracked.markers[0].point = 0;
    tracked.markers[0].position_in_rig = FittedInRig(0);
    points_in_rig.push_back(FittedInRig(0));
  }
  Eigen::Vector3d FittedInRig(int m) const {
    return tracked.rig_from_face * Eigen::Vector3d(neutral_in_face[m] + fitted.segment<3>(3 * m));
  }
  std::vector<int> Acquire() const {
    return PointsAtTheFittedFace(tracked, neutral_in_face, fitted, standard_error, points_in_rig,
                                 10.0, 1.5);
  }
  std::vector<std::optional<Eigen::Vector3d>> PlaceOnRays() const {
    return RayPointsAtTheFittedFace(tracked, neutral_in_face, fitted, standard_error, rays, 10.0,
                                    0.8);
  }
  // A camera 600 mm from the face looking at `target` (rig frame).
  SingleViewRay RayThrough(const Eigen::Vector3d& target) const {
    const Eigen::Vector3d camera_in_rig(-150, 40, 100);
    return {camera_in_rig, (target - camera_in_rig).normalized()};
  }
  std::vector<SingleViewRay> rays;
};

TEST(PointsAtTheFittedFace, AMissingMarkerTakesThePointAloneAtItsFittedPlace) {
  Scene scene;
  // Marker 1: one point 1.2 mm off its fitted place, another 4 mm off.
  scene.points_in_rig.push_back(scene.FittedInRig(1) + Eigen::Vector3d(1.2, 0, 0));
  scene.points_in_rig.push_back(scene.FittedInRig(1) + Eigen::Vector3d(0, 4, 0));
  // Marker 2: two points within the radius (which is its own cannot be told).
  scene.points_in_rig.push_back(scene.FittedInRig(2) + Eigen::Vector3d(0.5, 0, 0));
  scene.points_in_rig.push_back(scene.FittedInRig(2) + Eigen::Vector3d(0, -0.7, 0));
  // Marker 3: a point at its fitted place, but the seen markers do not place it.
  scene.points_in_rig.push_back(scene.FittedInRig(3));
  scene.standard_error[3] = 50.0;
  // Marker 4: only a point 1.6 mm off, beyond the radius.
  scene.points_in_rig.push_back(scene.FittedInRig(4) + Eigen::Vector3d(0, 0, 1.6));
  const std::vector<int> taken = scene.Acquire();
  EXPECT_EQ(taken, (std::vector<int>{-1, 1, -1, -1, -1, -1}));
}

TEST(PointsAtTheFittedFace, APointTakenOrNearAnotherMarkerIsNotTaken) {
  Scene scene;
  // Marker 1's fitted place holds the tracked marker 0's point: claimed.
  scene.fitted.segment<3>(3) = Eigen::Vector3d(-20, 0, 1);
  // Marker 2 and marker 3 fitted 1 mm apart, one point between them.
  scene.fitted.segment<3>(6) = Eigen::Vector3d(10, 0, 1);
  scene.fitted.segment<3>(9) = Eigen::Vector3d(-9, 0, 1);
  scene.points_in_rig.push_back(scene.FittedInRig(2) + Eigen::Vector3d(0.4, 0, 0));
  // Marker 5: a point at its place that also lies by marker 0's tracked position.
  scene.tracked.markers[0].position_in_rig = scene.FittedInRig(5) + Eigen::Vector3d(1.0, 0, 0);
  scene.points_in_rig.push_back(scene.FittedInRig(5));
  EXPECT_EQ(scene.Acquire(), std::vector<int>(6, -1));
}

TEST(PointsAtTheFittedFace, NothingIsTakenInAFrameThatWasNotLabelled) {
  Scene scene;
  scene.points_in_rig.push_back(scene.FittedInRig(1));
  EXPECT_EQ(scene.Acquire()[1], 1);
  scene.tracked.discarded = true;
  EXPECT_EQ(scene.Acquire()[1], -1);
  scene.tracked.discarded = false;
  scene.tracked.labelled = false;
  EXPECT_EQ(scene.Acquire()[1], -1);
}

TEST(RayPointsAtTheFittedFace, AMissingMarkerIsPlacedOnTheRayAlonePassingByItsFittedPlace) {
  Scene scene;
  // Marker 1 seen by one camera 0.5 mm across its ray from its fitted place: placed where the
  // ray passes nearest to that place, 0.5 mm from it.
  const Eigen::Vector3d truth_1 = scene.FittedInRig(1) + Eigen::Vector3d(0.3, 0.4, 0.0);
  scene.rays.push_back(scene.RayThrough(truth_1));
  // Marker 2: two rays pass by (which is its own cannot be told).
  scene.rays.push_back(scene.RayThrough(scene.FittedInRig(2) + Eigen::Vector3d(0.3, 0, 0)));
  scene.rays.push_back(scene.RayThrough(scene.FittedInRig(2) + Eigen::Vector3d(0, -0.4, 0)));
  // Marker 3: a ray through its place, but the seen markers do not place it.
  scene.rays.push_back(scene.RayThrough(scene.FittedInRig(3)));
  scene.standard_error[3] = 50.0;
  // Marker 4: a ray 1 mm from its place, beyond the radius.
  scene.rays.push_back(scene.RayThrough(scene.FittedInRig(4) + Eigen::Vector3d(0, 1.0, 0)));
  // Marker 5: a ray through its place from behind the camera.
  const Eigen::Vector3d behind = scene.FittedInRig(5) + Eigen::Vector3d(0, 0, 800);
  scene.rays.push_back({behind, (behind - scene.FittedInRig(5)).normalized()});
  // Marker 0 is tracked: a ray through its place is not its.
  scene.rays.push_back(scene.RayThrough(scene.FittedInRig(0)));

  const std::vector<std::optional<Eigen::Vector3d>> placed = scene.PlaceOnRays();
  ASSERT_EQ(placed.size(), 6u);
  ASSERT_TRUE(placed[1].has_value());
  const SingleViewRay& ray = scene.rays[0];
  const Eigen::Vector3d from_camera = *placed[1] - ray.origin_in_rig;
  EXPECT_LT((from_camera - from_camera.dot(ray.direction_in_rig) * ray.direction_in_rig).norm(),
            1e-9);  // On the ray,
  EXPECT_NEAR(ray.direction_in_rig.dot(scene.FittedInRig(1) - *placed[1]), 0.0, 1e-9);  // nearest.
  EXPECT_LT((*placed[1] - scene.FittedInRig(1)).norm(), 0.5 + 1e-9);
  for (const int m : {0, 2, 3, 4, 5}) EXPECT_FALSE(placed[m].has_value()) << "marker " << m;
}

TEST(RayPointsAtTheFittedFace, NotWhereTheRayPassesByAnotherMarker) {
  Scene scene;
  // Marker 1's ray also passes by marker 0's tracked position.
  scene.tracked.markers[0].position_in_rig = scene.FittedInRig(1) + Eigen::Vector3d(0.5, 0, 0);
  scene.rays.push_back(scene.RayThrough(scene.FittedInRig(1)));
  // Markers 2 and 3 fitted 0.5 mm apart, one ray between them.
  scene.fitted.segment<3>(9) = Eigen::Vector3d(-19.5, 0, 1);
  scene.rays.push_back(scene.RayThrough(scene.FittedInRig(2)));
  EXPECT_EQ(scene.PlaceOnRays(), std::vector<std::optional<Eigen::Vector3d>>(6));
  // Marker 4 lies on marker 5's line of sight, 20 mm nearer the camera: one ray passes through
  // both, and one detection shows one marker; nor is a ray a tracked marker lies on another's.
  Scene aligned;
  const Eigen::Vector3d camera_in_rig = aligned.FittedInRig(5) - 500.0 * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d sight = (aligned.FittedInRig(5) - camera_in_rig).normalized();
  aligned.fitted.segment<3>(12) = aligned.tracked.rig_from_face.Inverse().rotation *
                                  (aligned.FittedInRig(5) - 20.0 * sight -
                                   aligned.tracked.rig_from_face * aligned.neutral_in_face[4]);
  aligned.rays.push_back({camera_in_rig, sight});
  EXPECT_LT((aligned.FittedInRig(4) - (aligned.FittedInRig(5) - 20.0 * sight)).norm(), 1e-9);
  EXPECT_EQ(aligned.PlaceOnRays(), std::vector<std::optional<Eigen::Vector3d>>(6));
  aligned.tracked.markers[4].state = TrackedMarkerState::kRecovered;
  aligned.tracked.markers[4].position_in_rig = aligned.FittedInRig(4);
  EXPECT_EQ(aligned.PlaceOnRays(), std::vector<std::optional<Eigen::Vector3d>>(6));
  aligned.tracked.markers[4].position_in_rig = aligned.FittedInRig(4) + Eigen::Vector3d(3, 0, 0);
  EXPECT_TRUE(aligned.PlaceOnRays()[5].has_value());  // Marker 4 off the ray: 5 takes it.
  // Not in a frame that was not labelled, nor with the radius 0.
  Scene other;
  other.rays.push_back(other.RayThrough(other.FittedInRig(1)));
  EXPECT_TRUE(other.PlaceOnRays()[1].has_value());
  other.tracked.discarded = true;
  EXPECT_FALSE(other.PlaceOnRays()[1].has_value());
  other.tracked.discarded = false;
  EXPECT_FALSE(RayPointsAtTheFittedFace(other.tracked, other.neutral_in_face, other.fitted,
                                        other.standard_error, other.rays, 10.0, 0.0)[1]
                   .has_value());
}

TEST(PointsAtTheFittedFace, MismatchedSizesAreBadInput) {
  Scene scene;
  scene.standard_error.pop_back();
  EXPECT_THROW(scene.Acquire(), Error);
  EXPECT_THROW(scene.PlaceOnRays(), Error);
}

}  // namespace
}  // namespace facecap
