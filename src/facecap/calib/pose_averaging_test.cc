#include "facecap/calib/pose_averaging.h"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "facecap/geometry/rotation.h"

namespace facecap {
namespace {

TEST(PoseAveragingTest, AveragesNoisySamplesAndIgnoresGrossOutliers) {
  const Rigid3 truth =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.1, -0.4, 0.05), Eigen::Vector3d(-400, 10, 60));
  std::mt19937 random(3);
  std::normal_distribution<double> angle_noise(0.0, 0.002), translation_noise(0.0, 0.5);
  std::vector<Rigid3> samples;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d rotation_noise(angle_noise(random), angle_noise(random),
                                         angle_noise(random));
    samples.emplace_back(
        RotationVectorToMatrix(rotation_noise) * truth.rotation,
        truth.translation + Eigen::Vector3d(translation_noise(random), translation_noise(random),
                                            translation_noise(random)));
  }
  // A board numbered from the opposite corner in one camera: a half turn about its normal.
  samples.emplace_back(
      RotationVectorToMatrix(Eigen::Vector3d(0, 0, std::numbers::pi)) * truth.rotation,
      truth.translation + Eigen::Vector3d(200, 100, 0));
  samples.emplace_back(RotationVectorToMatrix(Eigen::Vector3d(0.3, 0, 0)) * truth.rotation,
                       truth.translation + Eigen::Vector3d(0, -300, 0));
  const Rigid3 average = RobustAveragePose(samples);
  const double angle_error =
      RotationAngleBetween(average.RotationQuaternion(), truth.RotationQuaternion());
  EXPECT_LT(angle_error, 0.002);
  EXPECT_LT((average.translation - truth.translation).norm(), 0.6);
  EXPECT_TRUE(IsRotationMatrix(average.rotation, 1e-12));
}

TEST(PoseAveragingTest, OneSampleIsItself) {
  const Rigid3 pose =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.5, 0.2, -1.0), Eigen::Vector3d(1, 2, 3));
  const Rigid3 average = RobustAveragePose({pose});
  EXPECT_LT((average.rotation - pose.rotation).norm(), 1e-12);
  EXPECT_EQ(average.translation, pose.translation);
}

}  // namespace
}  // namespace facecap
