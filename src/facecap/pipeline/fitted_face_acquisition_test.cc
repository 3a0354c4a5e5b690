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

TEST(PointsAtTheFittedFace, MismatchedSizesAreBadInput) {
  Scene scene;
  scene.standard_error.pop_back();
  EXPECT_THROW(scene.Acquire(), Error);
}

}  // namespace
}  // namespace facecap
