#include "facecap/geometry/robust_horn_alignment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace facecap {
namespace {

// Eight rigid markers of a head (mm, face frame) and the rig_from_face of a turned head.
const std::vector<Eigen::Vector3d> kRigidMarkers = {{0, 72, 20},   {26, 70, 16},  {-26, 70, 16},
                                                    {48, 62, 4},   {-48, 62, 4},  {0, 40, 30},
                                                    {66, 30, -20}, {-66, 30, -20}};

Rigid3 TurnedHead() {
  return Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0.5, -0.2), Eigen::Vector3d(30, -10, 800));
}

double RotationErrorDeg(const Rigid3& a, const Rigid3& b) {
  return Eigen::AngleAxisd(a.rotation * b.rotation.transpose()).angle() * 180 / M_PI;
}

// Each trial: Gaussian noise of 0.2 mm on every point, and one point (a different one each
// trial) off by 2 mm. Against the truth and against Horn on the seven good points alone.
TEST(RobustHornAlignment, OnePointOffByTwoMillimetresBarelyMovesThePose) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::uniform_real_distribution<double> direction(-1.0, 1.0);
  const Rigid3 truth = TurnedHead();
  double plain_sum = 0, robust_sum = 0, inliers_sum = 0, outlier_weight_sum = 0;
  const int trials = 200;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<Eigen::Vector3d> observed;
    for (const Eigen::Vector3d& p : kRigidMarkers)
      observed.push_back(truth * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    const size_t outlier = trial % kRigidMarkers.size();
    observed[outlier] +=
        2.0 * Eigen::Vector3d(direction(rng), direction(rng), direction(rng)).normalized();

    const HornAlignment plain = AlignHorn(kRigidMarkers, observed);
    const RobustHornAlignment robust = AlignHornRobust(kRigidMarkers, observed);
    std::vector<double> without_outlier(kRigidMarkers.size(), 1.0);
    without_outlier[outlier] = 0;
    const HornAlignment inliers = AlignHorn(kRigidMarkers, observed, without_outlier);
    ASSERT_TRUE(plain.ok() && robust.fit.ok() && inliers.ok());
    outlier_weight_sum += robust.weights[outlier];
    plain_sum += std::pow(RotationErrorDeg(plain.q_from_p, truth), 2);
    robust_sum += std::pow(RotationErrorDeg(robust.fit.q_from_p, truth), 2);
    inliers_sum += std::pow(RotationErrorDeg(inliers.q_from_p, truth), 2);
  }
  const double plain_rms = std::sqrt(plain_sum / trials);
  const double robust_rms = std::sqrt(robust_sum / trials);
  const double inliers_rms = std::sqrt(inliers_sum / trials);
  std::printf("rotation RMS: plain Horn %.4f deg, robust %.4f deg, good points only %.4f deg\n",
              plain_rms, robust_rms, inliers_rms);
  EXPECT_LT(outlier_weight_sum / trials, 0.1);
  EXPECT_LT(robust_rms, 0.6 * plain_rms);
  EXPECT_LT(robust_rms, 1.15 * inliers_rms);
}

// Points that all agree to the noise: the weights cost little accuracy against plain Horn.
TEST(RobustHornAlignment, WithoutOutliersItIsNearlyAsAccurateAsHorn) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.2);
  const Rigid3 truth = TurnedHead();
  double plain_sum = 0, robust_sum = 0;
  const int trials = 200;
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<Eigen::Vector3d> observed;
    for (const Eigen::Vector3d& p : kRigidMarkers)
      observed.push_back(truth * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    const HornAlignment plain = AlignHorn(kRigidMarkers, observed);
    const RobustHornAlignment robust = AlignHornRobust(kRigidMarkers, observed);
    ASSERT_TRUE(robust.fit.ok());
    plain_sum += std::pow(RotationErrorDeg(plain.q_from_p, truth), 2);
    robust_sum += std::pow(RotationErrorDeg(robust.fit.q_from_p, truth), 2);
  }
  const double plain_rms = std::sqrt(plain_sum / trials);
  const double robust_rms = std::sqrt(robust_sum / trials);
  std::printf("no outlier, rotation RMS: plain Horn %.4f deg, robust %.4f deg\n", plain_rms,
              robust_rms);
  EXPECT_LT(robust_rms, 1.15 * plain_rms);
}

TEST(RobustHornAlignment, TooFewPointsFailAsHornFails) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_EQ(AlignHornRobust(two, two).fit.status, AlignmentStatus::kTooFewPoints);
}

}  // namespace
}  // namespace facecap
