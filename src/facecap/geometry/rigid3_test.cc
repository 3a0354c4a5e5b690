#include "facecap/geometry/rigid3.h"

#include <gtest/gtest.h>

#include <random>

namespace facecap {
namespace {

Rigid3 RandomRigid(std::mt19937& rng) {
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  return Rigid3::FromRotationVector(
      Eigen::Vector3d(value(rng), value(rng), value(rng)),
      Eigen::Vector3d(100 * value(rng), 100 * value(rng), 100 * value(rng)));
}

TEST(Rigid3, AppliesRThenT) {
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  const Rigid3 b_from_a(rotation, Eigen::Vector3d(1, 2, 3));
  // Rz(90) takes x to y; then the translation.
  EXPECT_LT((b_from_a * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(1, 3, 3)).norm(), 1e-12);
}

TEST(Rigid3, InverseUndoesAndCompositionChains) {
  std::mt19937 rng(3);
  for (int i = 0; i < 50; ++i) {
    const Rigid3 b_from_a = RandomRigid(rng);
    const Rigid3 c_from_b = RandomRigid(rng);
    const Eigen::Vector3d x_a(10 * i, -5, 7);
    EXPECT_LT((b_from_a.Inverse() * (b_from_a * x_a) - x_a).norm(), 1e-10);
    EXPECT_LT(((c_from_b * b_from_a) * x_a - c_from_b * (b_from_a * x_a)).norm(), 1e-10);
    const Eigen::Matrix<double, 3, 4> matrix = b_from_a.ToMatrix();
    EXPECT_LT((matrix * x_a.homogeneous() - b_from_a * x_a).norm(), 1e-10);
  }
}

TEST(Rigid3, RotationVectorRoundTrip) {
  const Eigen::Vector3d rotation_vector(0.2, -0.4, 0.1);
  const Rigid3 transform = Rigid3::FromRotationVector(rotation_vector, Eigen::Vector3d::Zero());
  EXPECT_LT((transform.RotationVector() - rotation_vector).norm(), 1e-12);
}

}  // namespace
}  // namespace facecap
