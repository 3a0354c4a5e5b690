#include "facecap/geometry/rotation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

namespace facecap {
namespace {

std::vector<Eigen::Vector3d> SampleRotationVectors() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> direction(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(0.0, std::numbers::pi - 1e-6);
  std::vector<Eigen::Vector3d> samples = {Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-10, 0, 0),
                                          Eigen::Vector3d(0, 0, std::numbers::pi - 1e-9)};
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d axis(direction(rng), direction(rng), direction(rng));
    samples.push_back(axis.normalized() * angle(rng));
  }
  return samples;
}

TEST(Rotation, MatrixAgreesWithOpenCvRodrigues) {
  for (const Eigen::Vector3d& rotation_vector : SampleRotationVectors()) {
    cv::Mat rvec =
        (cv::Mat_<double>(3, 1) << rotation_vector.x(), rotation_vector.y(), rotation_vector.z());
    cv::Mat rmat;
    cv::Rodrigues(rvec, rmat);
    Eigen::Matrix3d expected;
    cv::cv2eigen(rmat, expected);
    EXPECT_LT((RotationVectorToMatrix(rotation_vector) - expected).norm(), 1e-12);
  }
}

TEST(Rotation, RoundTripsThroughMatrixAndQuaternion) {
  for (const Eigen::Vector3d& rotation_vector : SampleRotationVectors()) {
    const Eigen::Vector3d from_matrix =
        MatrixToRotationVector(RotationVectorToMatrix(rotation_vector));
    // Near pi the sign of the axis is ambiguous: compare the rotations, not the vectors.
    EXPECT_LT(
        (RotationVectorToMatrix(from_matrix) - RotationVectorToMatrix(rotation_vector)).norm(),
        1e-9);
    if (rotation_vector.norm() < 3.0) {
      EXPECT_LT((from_matrix - rotation_vector).norm(), 1e-9);
    }
    const Eigen::Vector3d from_quaternion =
        QuaternionToRotationVector(RotationVectorToQuaternion(rotation_vector));
    if (rotation_vector.norm() < 3.0) {
      EXPECT_LT((from_quaternion - rotation_vector).norm(), 1e-12);
    }
  }
}

TEST(Rotation, AngleBetweenIsTheAngleOfTheRelativeRotation) {
  const Eigen::Quaterniond a = RotationVectorToQuaternion(Eigen::Vector3d(0.1, -0.2, 0.3));
  const Eigen::Quaterniond delta = RotationVectorToQuaternion(Eigen::Vector3d(0, 0.25, 0));
  EXPECT_NEAR(RotationAngleBetween(a, a * delta), 0.25, 1e-12);
  EXPECT_NEAR(RotationAngleBetween(a, a), 0.0, 1e-12);
}

TEST(Rotation, IsRotationMatrixRejectsReflectionsAndScale) {
  EXPECT_TRUE(IsRotationMatrix(RotationVectorToMatrix(Eigen::Vector3d(0.3, 0.2, 0.1))));
  EXPECT_FALSE(IsRotationMatrix(Eigen::Vector3d(1, 1, -1).asDiagonal().toDenseMatrix()));
  EXPECT_FALSE(IsRotationMatrix(1.001 * Eigen::Matrix3d::Identity()));
  Eigen::Matrix3d with_nan = Eigen::Matrix3d::Identity();
  with_nan(0, 1) = std::nan("");
  EXPECT_FALSE(IsRotationMatrix(with_nan));
}

}  // namespace
}  // namespace facecap
