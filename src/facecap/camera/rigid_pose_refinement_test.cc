#include "facecap/camera/rigid_pose_refinement.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "facecap/camera/standard_rigs.h"

namespace facecap {
namespace {

// Eight points of a head (mm, object frame) in front of the paper's rig.
const std::vector<Eigen::Vector3d> kObjectPoints = {{0, -72, 20},   {26, -70, 16},  {-26, -70, 16},
                                                    {48, -62, 4},   {-48, -62, 4},  {0, -40, 30},
                                                    {66, -30, -20}, {-66, -30, -20}};

Rigid3 TruePose(const Rig& rig) {
  return Rigid3::FromRotationVector(Eigen::Vector3d(3.0, 0.3, 0.1), StandardRigTargetInRig(rig));
}

std::vector<RigidPoseObservation> Observe(const Rig& rig, const Rigid3& pose, double noise_px,
                                          std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<RigidPoseObservation> observations;
  for (int c = 0; c < rig.size(); ++c) {
    for (const Eigen::Vector3d& point : kObjectPoints) {
      const std::optional<Eigen::Vector2d> pixel = rig.cameras[c].Project(pose * point);
      if (!pixel) continue;
      observations.push_back({c, point, *pixel + Eigen::Vector2d(noise(*rng), noise(*rng))});
    }
  }
  return observations;
}

double RotationErrorDeg(const Rigid3& a, const Rigid3& b) {
  return Eigen::AngleAxisd(a.rotation * b.rotation.transpose()).angle() * 180 / M_PI;
}

// Exact observations (the rig's lens distortion included) from a start 2 deg and 5 mm off.
TEST(RigidPoseRefinement, ConvergesToTheExactPoseWithoutNoise) {
  const Rig rig = MakePaperRig();
  const Rigid3 truth = TruePose(rig);
  std::mt19937 rng(1);
  const std::vector<RigidPoseObservation> observations = Observe(rig, truth, 0, &rng);
  Rigid3 start = truth;
  start.rotation =
      Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized()) * truth.rotation;
  start.translation += Eigen::Vector3d(3, -4, 0);
  const RigidPoseRefinement refined = RefineRigidPose(rig, observations, start);
  ASSERT_TRUE(refined.ok);
  EXPECT_LT(RotationErrorDeg(refined.rig_from_object, truth), 1e-6);
  EXPECT_LT((refined.rig_from_object.translation - truth.translation).norm(), 1e-5);
  EXPECT_LT(refined.rms_px, 1e-6);
  // Gauss-Newton with the exact Jacobian converges quadratically: to 1e-9 in 4 steps here.
  EXPECT_LE(refined.iterations, 5) << "iterations";
}

// 0.15 px of noise and one observation 6 px off (a blob merged with a neighbour): the Cauchy
// weights keep the pose near the one refined without that observation.
TEST(RigidPoseRefinement, OneObservationFarOffBarelyMovesThePose) {
  const Rig rig = MakePaperRig();
  const Rigid3 truth = TruePose(rig);
  std::mt19937 rng(5);
  // Weights all near 1: plain least squares.
  RigidPoseRefinementOptions plain;
  plain.noise_px = 1e6;
  double with_sum = 0, without_sum = 0, plain_sum = 0;
  const int trials = 50;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<RigidPoseObservation> observations = Observe(rig, truth, 0.15, &rng);
    std::vector<RigidPoseObservation> clean = observations;
    observations[trial % observations.size()].pixel += Eigen::Vector2d(6, 0);
    clean.erase(clean.begin() + trial % clean.size());
    const RigidPoseRefinement with = RefineRigidPose(rig, observations, truth);
    const RigidPoseRefinement without = RefineRigidPose(rig, clean, truth);
    const RigidPoseRefinement least_squares = RefineRigidPose(rig, observations, truth, plain);
    ASSERT_TRUE(with.ok && without.ok && least_squares.ok);
    plain_sum += std::pow(RotationErrorDeg(least_squares.rig_from_object, truth), 2);
    with_sum += std::pow(RotationErrorDeg(with.rig_from_object, truth), 2);
    without_sum += std::pow(RotationErrorDeg(without.rig_from_object, truth), 2);
  }
  const double with_rms = std::sqrt(with_sum / trials);
  const double without_rms = std::sqrt(without_sum / trials);
  const double plain_rms = std::sqrt(plain_sum / trials);
  std::printf(
      "rotation RMS with one observation 6 px off %.4f deg (plain least squares %.4f deg), "
      "without it %.4f deg\n",
      with_rms, plain_rms, without_rms);
  EXPECT_LT(with_rms, 1.3 * without_rms);
  EXPECT_GT(plain_rms, 1.5 * with_rms);
}

TEST(RigidPoseRefinement, TooFewObservationsOrAPointBehindACameraAreNotRefined) {
  const Rig rig = MakePaperRig();
  const Rigid3 truth = TruePose(rig);
  std::mt19937 rng(2);
  std::vector<RigidPoseObservation> observations = Observe(rig, truth, 0, &rng);
  observations.resize(2);
  EXPECT_FALSE(RefineRigidPose(rig, observations, truth).ok);
  Rigid3 behind = truth;
  behind.translation = -truth.translation;
  EXPECT_FALSE(RefineRigidPose(rig, Observe(rig, truth, 0, &rng), behind).ok);
}

}  // namespace
}  // namespace facecap
