#include "facecap/track/motion_model.h"

#include <gtest/gtest.h>

#include <vector>

#include "facecap/geometry/rotation.h"

namespace facecap {
namespace {

constexpr double kCycle = 1.0 / 30.0;

Eigen::Vector3d Quadratic(double time) {
  return Eigen::Vector3d(3.0, -1.0, 0.5) + time * Eigen::Vector3d(20.0, 5.0, -8.0) +
         0.5 * time * time * Eigen::Vector3d(-300.0, 120.0, 40.0);
}

TEST(EstimateVectorMotion, ExactForConstantAcceleration) {
  const std::vector<Eigen::Vector3d> history = {Quadratic(0.0), Quadratic(kCycle),
                                                Quadratic(2 * kCycle)};
  MotionModelOptions options;
  options.cycle_time_s = kCycle;
  const VectorMotion<Eigen::Vector3d> motion =
      EstimateVectorMotion<Eigen::Vector3d>(history, options);
  EXPECT_EQ(motion.frames_used, 3);
  EXPECT_LT((motion.acceleration - Eigen::Vector3d(-300.0, 120.0, 40.0)).norm(), 1e-8);
  for (const double horizon : {kCycle, 2 * kCycle, 0.5 * kCycle}) {
    EXPECT_LT((motion.Predict(horizon) - Quadratic(2 * kCycle + horizon)).norm(), 1e-10);
  }
}

TEST(EstimateVectorMotion, PapersVelocityLagsByHalfTheAccelerationTerm) {
  const std::vector<Eigen::Vector3d> history = {Quadratic(0.0), Quadratic(kCycle),
                                                Quadratic(2 * kCycle)};
  MotionModelOptions options;
  options.cycle_time_s = kCycle;
  options.velocity = VelocityEstimate::kPaper;
  const VectorMotion<Eigen::Vector3d> motion =
      EstimateVectorMotion<Eigen::Vector3d>(history, options);
  // v = (s_k - s_{k-1}) / t is the velocity half a cycle back: Eq. 2 then misses a t^2 / 2.
  const Eigen::Vector3d lag = 0.5 * kCycle * kCycle * Eigen::Vector3d(-300.0, 120.0, 40.0);
  EXPECT_LT((Quadratic(3 * kCycle) - motion.Predict(kCycle) - lag).norm(), 1e-10);
  EXPECT_LT(((history[2] - history[1]) / kCycle - motion.velocity).norm(), 1e-10);
}

TEST(EstimateVectorMotion, FallsBackWithFewerFrames) {
  MotionModelOptions options;
  options.cycle_time_s = kCycle;
  const std::vector<Eigen::Vector3d> two = {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(2, 2, 1)};
  const VectorMotion<Eigen::Vector3d> constant_velocity =
      EstimateVectorMotion<Eigen::Vector3d>(two, options);
  EXPECT_EQ(constant_velocity.frames_used, 2);
  EXPECT_LT((constant_velocity.Predict(kCycle) - Eigen::Vector3d(3, 2, -1)).norm(), 1e-12);
  const VectorMotion<Eigen::Vector3d> constant_position =
      EstimateVectorMotion<Eigen::Vector3d>(std::span(two).first(1), options);
  EXPECT_EQ(constant_position.frames_used, 1);
  EXPECT_EQ(constant_position.Predict(kCycle), two[0]);
  EXPECT_THROW(EstimateVectorMotion<Eigen::Vector3d>({}, options), Error);
  options.cycle_time_s = 0;
  EXPECT_THROW(EstimateVectorMotion<Eigen::Vector3d>(two, options), Error);
}

TEST(EstimateVectorMotion, StackedDisplacements) {
  // Four frames of 40 stacked marker coordinates; only the last three count.
  std::vector<Eigen::VectorXd> history;
  for (int frame = 0; frame < 4; ++frame) {
    const double time = frame * kCycle;
    history.push_back(Eigen::VectorXd::LinSpaced(40, 0.0, 1.0) * (1.0 + 4.0 * time) +
                      Eigen::VectorXd::Constant(40, 25.0 * time * time));
  }
  history[0].setConstant(1e9);  // Outside the three-frame window.
  MotionModelOptions options;
  options.cycle_time_s = kCycle;
  const VectorMotion<Eigen::VectorXd> motion =
      EstimateVectorMotion<Eigen::VectorXd>(history, options);
  const double next = 4 * kCycle;
  const Eigen::VectorXd expected = Eigen::VectorXd::LinSpaced(40, 0.0, 1.0) * (1.0 + 4.0 * next) +
                                   Eigen::VectorXd::Constant(40, 25.0 * next * next);
  EXPECT_LT((motion.Predict(kCycle) - expected).lpNorm<Eigen::Infinity>(), 1e-10);
}

// A head turning about a fixed (tilted) axis with constant angular acceleration while its
// centre accelerates: rig_from_face at time t.
Rigid3 HeadPose(double time) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1.0, -0.3).normalized();
  const double angle = 0.1 + 1.5 * time - 4.0 * time * time;
  return Rigid3(RotationVectorToMatrix(angle * axis) *
                    RotationVectorToMatrix(Eigen::Vector3d(0.05, -0.4, 0.1)),
                Quadratic(time) + Eigen::Vector3d(0, 0, 700));
}

TEST(EstimatePoseMotion, ExactForConstantAngularAcceleration) {
  const std::vector<Rigid3> history = {HeadPose(0.0), HeadPose(kCycle), HeadPose(2 * kCycle)};
  MotionModelOptions options;
  options.cycle_time_s = kCycle;
  const PoseMotion motion = EstimatePoseMotion(history, options);
  EXPECT_EQ(motion.frames_used, 3);
  for (const double horizon : {kCycle, 3 * kCycle}) {
    const Rigid3 predicted = motion.Predict(horizon);
    const Rigid3 truth = HeadPose(2 * kCycle + horizon);
    EXPECT_LT((predicted.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((predicted.translation - truth.translation).norm(), 1e-9);
  }
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1.0, -0.3).normalized();
  EXPECT_LT((motion.angular_acceleration - (-8.0) * axis).norm(), 1e-7);
}

TEST(EstimatePoseMotion, FallsBackWithFewerFrames) {
  MotionModelOptions options;
  options.cycle_time_s = kCycle;
  const std::vector<Rigid3> two = {HeadPose(0.0), HeadPose(kCycle)};
  const PoseMotion constant_velocity = EstimatePoseMotion(two, options);
  EXPECT_EQ(constant_velocity.frames_used, 2);
  // Constant velocity: the same relative rotation again.
  const Eigen::Matrix3d step = two[1].rotation * two[0].rotation.transpose();
  EXPECT_LT(
      (constant_velocity.Predict(kCycle).rotation - step * two[1].rotation).cwiseAbs().maxCoeff(),
      1e-12);
  EXPECT_LT((constant_velocity.Predict(kCycle).translation -
             (2 * two[1].translation - two[0].translation))
                .norm(),
            1e-9);
  const PoseMotion constant = EstimatePoseMotion(std::span(two).first(1), options);
  EXPECT_LT((constant.Predict(kCycle).rotation - two[0].rotation).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(constant.Predict(kCycle).translation, two[0].translation);
}

}  // namespace
}  // namespace facecap
