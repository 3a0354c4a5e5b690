#include "facecap/geometry/horn_alignment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "facecap/geometry/rotation.h"

namespace facecap {
namespace {

Rigid3 RandomRigid(std::mt19937& rng) {
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  // Angles up to pi: the quaternion eigenvector has no trouble near a half turn.
  Eigen::Vector3d axis(value(rng), value(rng), value(rng));
  axis.normalize();
  const double angle = M_PI * std::abs(value(rng));
  return Rigid3::FromRotationVector(
      angle * axis, Eigen::Vector3d(200 * value(rng), 200 * value(rng), 200 * value(rng)));
}

std::vector<Eigen::Vector3d> RandomCloud(std::mt19937& rng, int count) {
  std::normal_distribution<double> value(0.0, 60.0);
  std::vector<Eigen::Vector3d> cloud(count);
  for (Eigen::Vector3d& point : cloud) point = {value(rng), value(rng), 0.5 * value(rng)};
  return cloud;
}

std::vector<Eigen::Vector3d> Transform(const Rigid3& q_from_p,
                                       const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> result;
  for (const Eigen::Vector3d& point : points) result.push_back(q_from_p * point);
  return result;
}

Eigen::Matrix4d Umeyama(const std::vector<Eigen::Vector3d>& p,
                        const std::vector<Eigen::Vector3d>& q) {
  Eigen::Matrix3Xd source(3, p.size()), target(3, q.size());
  for (size_t n = 0; n < p.size(); ++n) {
    source.col(n) = p[n];
    target.col(n) = q[n];
  }
  return Eigen::umeyama(source, target, /*with_scaling=*/false);
}

TEST(AlignHorn, ExactWithoutNoise) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Rigid3 truth = RandomRigid(rng);
    const std::vector<Eigen::Vector3d> p = RandomCloud(rng, 3 + trial % 20);
    const HornAlignment result = AlignHorn(p, Transform(truth, p));
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_LT((result.q_from_p.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((result.q_from_p.translation - truth.translation).norm(), 1e-9);
    EXPECT_LT(result.rms_residual, 1e-9);
  }
}

TEST(AlignHorn, PlanarPointsAreEnough) {
  std::mt19937 rng(2);
  std::vector<Eigen::Vector3d> p = RandomCloud(rng, 6);
  for (Eigen::Vector3d& point : p) point.z() = 0.0;
  const Rigid3 truth = RandomRigid(rng);
  const HornAlignment result = AlignHorn(p, Transform(truth, p));
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_LT((result.q_from_p.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(AlignHorn, AgreesWithUmeyamaUnderNoise) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.5);
  for (int trial = 0; trial < 200; ++trial) {
    const Rigid3 truth = RandomRigid(rng);
    const std::vector<Eigen::Vector3d> p = RandomCloud(rng, 4 + trial % 30);
    std::vector<Eigen::Vector3d> q = Transform(truth, p);
    for (Eigen::Vector3d& point : q) point += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const HornAlignment result = AlignHorn(p, q);
    ASSERT_TRUE(result.ok()) << result.message;
    const Eigen::Matrix4d reference = Umeyama(p, q);
    EXPECT_LT((result.q_from_p.rotation - reference.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(),
              1e-9);
    EXPECT_LT((result.q_from_p.translation - reference.topRightCorner<3, 1>()).norm(), 1e-8);
  }
}

TEST(AlignHorn, IntegerWeightsEqualRepeatedPoints) {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Rigid3 truth = RandomRigid(rng);
  const std::vector<Eigen::Vector3d> p = RandomCloud(rng, 10);
  std::vector<Eigen::Vector3d> q = Transform(truth, p);
  for (Eigen::Vector3d& point : q) point += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  std::vector<double> weights;
  std::vector<Eigen::Vector3d> repeated_p, repeated_q;
  for (size_t n = 0; n < p.size(); ++n) {
    weights.push_back(static_cast<double>(n % 4));  // Includes zero weights.
    for (size_t copy = 0; copy < n % 4; ++copy) {
      repeated_p.push_back(p[n]);
      repeated_q.push_back(q[n]);
    }
  }
  const HornAlignment weighted = AlignHorn(p, q, weights);
  const HornAlignment repeated = AlignHorn(repeated_p, repeated_q);
  ASSERT_TRUE(weighted.ok() && repeated.ok());
  EXPECT_LT((weighted.q_from_p.rotation - repeated.q_from_p.rotation).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((weighted.q_from_p.translation - repeated.q_from_p.translation).norm(), 1e-8);
  EXPECT_NEAR(weighted.rms_residual, repeated.rms_residual, 1e-9);
  const Eigen::Matrix4d reference = Umeyama(repeated_p, repeated_q);
  EXPECT_LT((weighted.q_from_p.rotation - reference.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(),
            1e-9);
}

TEST(AlignHorn, NeverReturnsAReflection) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<Eigen::Vector3d> p = RandomCloud(rng, 8);
    std::vector<Eigen::Vector3d> mirrored = p;
    for (Eigen::Vector3d& point : mirrored) point.x() = -point.x();  // det -1 would fit exactly.
    const HornAlignment result = AlignHorn(p, mirrored);
    ASSERT_TRUE(result.ok());
    EXPECT_TRUE(IsRotationMatrix(result.q_from_p.rotation, 1e-12));
    EXPECT_GT(result.rms_residual, 1.0);  // A proper rotation cannot fit a mirror image.
    // The best proper rotation, as Umeyama's (whose SVD correction also keeps det +1).
    const Eigen::Matrix4d reference = Umeyama(p, mirrored);
    EXPECT_LT((result.q_from_p.rotation - reference.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(),
              1e-6);
  }
}

TEST(AlignHorn, ReportsDegenerateInput) {
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_EQ(AlignHorn(two, two).status, AlignmentStatus::kTooFewPoints);

  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {10, 10, 0}, {25, 25, 0}, {-7, -7, 0}};
  EXPECT_EQ(AlignHorn(line, line).status, AlignmentStatus::kDegenerate);

  const std::vector<Eigen::Vector3d> triangle = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}};
  const std::vector<Eigen::Vector3d> collapsed(3, Eigen::Vector3d(5, 5, 5));
  EXPECT_EQ(AlignHorn(triangle, collapsed).status, AlignmentStatus::kDegenerate);

  const std::vector<double> two_weighted = {1.0, 0.0, 1.0};
  EXPECT_EQ(AlignHorn(triangle, triangle, two_weighted).status, AlignmentStatus::kTooFewPoints);
  const std::vector<double> negative = {1.0, -1.0, 1.0};
  EXPECT_EQ(AlignHorn(triangle, triangle, negative).status, AlignmentStatus::kInvalidInput);
  EXPECT_EQ(AlignHorn(triangle, two).status, AlignmentStatus::kInvalidInput);
  EXPECT_TRUE(AlignHorn(triangle, triangle).ok());
}

}  // namespace
}  // namespace facecap
