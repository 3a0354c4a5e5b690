#include "facecap/calib/rig_accuracy.h"

#include <gtest/gtest.h>

#include <numbers>

#include "facecap/camera/standard_rigs.h"
#include "facecap/geometry/rotation.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180;

Eigen::Matrix3d RotationAboutY(double angle_deg) {
  return Eigen::AngleAxisd(angle_deg * kRadPerDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

TEST(RigAccuracyTest, TheTruthItselfHasNoError) {
  const Rig truth = MakePaperRig();
  const RigAccuracy accuracy = MeasureRigAccuracy(truth, truth);
  ASSERT_EQ(accuracy.cameras.size(), 3u);
  ASSERT_EQ(accuracy.pairs.size(), 3u);
  EXPECT_LT(accuracy.MaxModelPx(), 1e-6);
  EXPECT_LT(accuracy.MaxLensPx(), 1e-6);
  EXPECT_EQ(accuracy.MaxFocalErrorPercent(), 0);
  EXPECT_EQ(accuracy.MaxPrincipalPointPx(), 0);
  EXPECT_LT(accuracy.MaxBaselineMm(), 1e-9);
  EXPECT_LT(accuracy.MaxRelativeRotationDeg(), 1e-9);
}

TEST(RigAccuracyTest, IntrinsicErrorsAreReportedPerCamera) {
  const Rig truth = MakePaperRig();
  Rig estimate = truth;
  estimate.cameras[1].fy *= 1.001;
  estimate.cameras[2].cx += 0.6;
  estimate.cameras[2].cy -= 0.8;
  const RigAccuracy accuracy = MeasureRigAccuracy(truth, estimate);
  EXPECT_EQ(accuracy.cameras[0].focal_error_percent, 0);
  EXPECT_NEAR(accuracy.cameras[1].focal_error_percent, 0.1, 1e-9);
  EXPECT_NEAR(accuracy.cameras[2].principal_point_px, 1.0, 1e-9);
  EXPECT_NEAR(accuracy.MaxPrincipalPointPx(), 1.0, 1e-9);
  // fy 0.1% long moves the image's top and bottom rows by 0.1% of 240 px.
  EXPECT_NEAR(accuracy.cameras[1].lens_px, 0.24, 0.02);
  // A shifted principal point moves every pixel alike in the camera's own frame.
  EXPECT_NEAR(accuracy.cameras[2].lens_px, 1.0, 0.01);
  // Poses are untouched: baselines and relative rotations are exact.
  EXPECT_LT(accuracy.MaxBaselineMm(), 1e-9);
  EXPECT_LT(accuracy.MaxRelativeRotationDeg(), 1e-9);
}

// The rig frame is camera 0's: an estimate whose camera 0 (and with it the whole rig) is turned
// a little is as good a calibration, and only the lens figure sees the turn.
TEST(RigAccuracyTest, ATurnOfTheWholeRigIsNoError) {
  const Rig truth = MakePaperRig();
  Rig estimate = truth;
  const Rigid3 truth_from_estimate_rig(RotationAboutY(0.5), Eigen::Vector3d::Zero());
  for (Camera& camera : estimate.cameras) {
    camera.cam_from_rig = camera.cam_from_rig * truth_from_estimate_rig;
  }
  const RigAccuracy accuracy = MeasureRigAccuracy(truth, estimate);
  EXPECT_LT(accuracy.MaxModelPx(), 1e-6);
  EXPECT_LT(accuracy.MaxBaselineMm(), 1e-9);
  EXPECT_LT(accuracy.MaxRelativeRotationDeg(), 1e-9);
  EXPECT_LT(accuracy.MaxLensPx(), 1e-6);
  EXPECT_NEAR(MatrixToRotationVector(accuracy.estimate_from_truth_rig.rotation).norm() / kRadPerDeg,
              0.5, 1e-6);
}

TEST(RigAccuracyTest, PoseErrorsShowInBaselinesRotationsAndTheModel) {
  const Rig truth = MakePaperRig();
  Rig estimate = truth;
  // Camera 2 0.3 mm farther along the rig's x, camera 1 turned by 0.1 deg about its y axis.
  estimate.cameras[2].cam_from_rig.translation -=
      estimate.cameras[2].cam_from_rig.rotation * Eigen::Vector3d(0.3, 0, 0);
  estimate.cameras[1].cam_from_rig =
      Rigid3(RotationAboutY(0.1), Eigen::Vector3d::Zero()) * estimate.cameras[1].cam_from_rig;
  const RigAccuracy accuracy = MeasureRigAccuracy(truth, estimate);
  ASSERT_EQ(accuracy.pairs[1].camera_a, 0);
  ASSERT_EQ(accuracy.pairs[1].camera_b, 2);
  EXPECT_NEAR(accuracy.pairs[0].relative_rotation_deg, 0.1, 1e-9);  // cam0-cam1
  EXPECT_NEAR(accuracy.pairs[1].relative_rotation_deg, 0.0, 1e-9);  // cam0-cam2
  EXPECT_NEAR(accuracy.pairs[2].relative_rotation_deg, 0.1, 1e-9);  // cam1-cam2
  EXPECT_LT(accuracy.pairs[0].baseline_mm, 1e-9);
  EXPECT_GT(accuracy.pairs[1].baseline_mm, 0.05);
  EXPECT_LT(accuracy.MaxBaselineMm(), 0.3 + 1e-9);
  // 0.1 deg at f = 1200 px is about 2 px, spread by the alignment over the three cameras.
  EXPECT_GT(accuracy.MaxModelPx(), 0.5);
  EXPECT_LT(accuracy.MaxModelPx(), 2.2);
  // Intrinsics are untouched.
  EXPECT_LT(accuracy.MaxLensPx(), 1e-6);
}

TEST(RigAccuracyTest, RigsOfDifferentCamerasAreRejected) {
  const Rig truth = MakePaperRig();
  Rig renamed = truth;
  renamed.cameras[1].name = "left";
  EXPECT_THROW(MeasureRigAccuracy(truth, renamed), Error);
  Rig fewer = truth;
  fewer.cameras.pop_back();
  EXPECT_THROW(MeasureRigAccuracy(truth, fewer), Error);
}

TEST(RigAccuracyTest, JsonHoldsTheMaximaAndEveryCameraAndPair) {
  const Rig truth = MakePaperRig();
  Rig estimate = truth;
  estimate.cameras[0].fx *= 1.002;
  const nlohmann::json json = RigAccuracyJson(MeasureRigAccuracy(truth, estimate));
  EXPECT_NEAR(json["max"]["focal_error_percent"].get<double>(), 0.2, 1e-9);
  ASSERT_EQ(json["cameras"].size(), 3u);
  EXPECT_EQ(json["cameras"][0]["name"], "cam0");
  ASSERT_EQ(json["pairs"].size(), 3u);
  EXPECT_EQ(json["pairs"][2]["cameras"], nlohmann::json({"cam1", "cam2"}));
}

}  // namespace
}  // namespace facecap
