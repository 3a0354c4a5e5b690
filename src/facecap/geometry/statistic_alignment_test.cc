#include "facecap/geometry/statistic_alignment.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <random>
#include <vector>

#include "facecap/geometry/rotation.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

Rigid3 RandomRigid(std::mt19937& rng) {
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  Eigen::Vector3d axis(value(rng), value(rng), value(rng));
  return Rigid3::FromRotationVector(M_PI * std::abs(value(rng)) * axis.normalized(),
                                    Eigen::Vector3d(300 * value(rng), 300 * value(rng), 800));
}

// A face-sized cloud with well separated principal moments (spreads 70, 45, 20 mm), tilted so
// that its axes are not the coordinate axes.
std::vector<Eigen::Vector3d> AnisotropicCloud(std::mt19937& rng, int count) {
  std::normal_distribution<double> value(0.0, 1.0);
  const Eigen::Matrix3d tilt = RotationVectorToMatrix(Eigen::Vector3d(0.3, -0.2, 0.5));
  std::vector<Eigen::Vector3d> cloud(count);
  for (Eigen::Vector3d& point : cloud) {
    point = tilt * Eigen::Vector3d(70 * value(rng), 45 * value(rng), 20 * value(rng));
  }
  return cloud;
}

std::vector<Eigen::Vector3d> TransformAndShuffle(const Rigid3& q_from_p,
                                                 const std::vector<Eigen::Vector3d>& points,
                                                 std::mt19937& rng) {
  std::vector<Eigen::Vector3d> result;
  for (const Eigen::Vector3d& point : points) result.push_back(q_from_p * point);
  std::shuffle(result.begin(), result.end(), rng);
  return result;
}

Eigen::Matrix3d Axes(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& point : points) centroid += point;
  centroid /= points.size();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& point : points) {
    scatter += (point - centroid) * (point - centroid).transpose();
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors();
}

TEST(AlignStatistic, RecoversRotationWithoutCorrespondences) {
  std::mt19937 rng(1);
  int naive_sign_wrong = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const std::vector<Eigen::Vector3d> p = AnisotropicCloud(rng, 40);
    const Rigid3 truth = RandomRigid(rng);
    const std::vector<Eigen::Vector3d> q = TransformAndShuffle(truth, p, rng);
    const StatisticAlignment result = AlignStatistic(p, q);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_LT((result.q_from_p.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((result.q_from_p.translation - truth.translation).norm(), 1e-8);
    EXPECT_LT(result.nearest_neighbour_rms, 1e-8);
    // The eigenvectors' own signs are arbitrary: R = U_y U_x^T without the sign choice is
    // wrong in a good share of the trials, so this test fails when the choice is broken.
    const Eigen::Matrix3d naive = Axes(q) * Axes(p).transpose();
    if ((naive - truth.rotation).cwiseAbs().maxCoeff() > 1e-6) ++naive_sign_wrong;
  }
  EXPECT_GT(naive_sign_wrong, 20);
}

TEST(AlignStatistic, NoisyCloudLandsNearTruth) {
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<Eigen::Vector3d> p = AnisotropicCloud(rng, 60);
    const Rigid3 truth = RandomRigid(rng);
    std::vector<Eigen::Vector3d> q = TransformAndShuffle(truth, p, rng);
    for (Eigen::Vector3d& point : q) point += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const StatisticAlignment result = AlignStatistic(p, q);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_LT(
        RotationAngleBetween(result.q_from_p.RotationQuaternion(), truth.RotationQuaternion()),
        0.05);
  }
}

TEST(AlignStatistic, SignChoiceNearPreviousPose) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<Eigen::Vector3d> p = AnisotropicCloud(rng, 30);
    const Rigid3 truth = RandomRigid(rng);
    const std::vector<Eigen::Vector3d> q = TransformAndShuffle(truth, p, rng);
    // The previous frame's pose, 10 degrees off the current one.
    const Rigid3 previous =
        Rigid3::FromRotationVector(Eigen::Vector3d(0.17, 0.0, 0.0), Eigen::Vector3d::Zero()) *
        truth;
    const StatisticAlignment result = AlignStatisticNear(p, q, previous);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_LT((result.q_from_p.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_TRUE(IsRotationMatrix(result.q_from_p.rotation, 1e-12));
  }
}

TEST(AlignStatistic, PreviousPoseDecidesBetweenSymmetricFits) {
  // A cloud symmetric under a half turn about its long axis: both sign choices map P onto Q
  // exactly, and only the previous pose can tell them apart.
  std::vector<Eigen::Vector3d> p;
  for (const double x : {-60.0, -25.0, 10.0, 50.0}) {
    p.push_back({x, 30.0 + 0.1 * x, 8.0});
    p.push_back({x, -(30.0 + 0.1 * x), -8.0});
  }
  const Rigid3 half_turn =
      Rigid3::FromRotationVector(Eigen::Vector3d(M_PI, 0, 0), Eigen::Vector3d::Zero());
  const Rigid3 truth =
      Rigid3::FromRotationVector(Eigen::Vector3d(0.1, 0.4, -0.2), Eigen::Vector3d(1, 2, 3));
  std::vector<Eigen::Vector3d> q;
  for (const Eigen::Vector3d& point : p) q.push_back(truth * point);
  for (const Rigid3& expected : {truth, truth * half_turn}) {
    const StatisticAlignment result = AlignStatisticNear(p, q, expected);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_LT((result.q_from_p.rotation - expected.rotation).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(result.nearest_neighbour_rms, 1e-9);
  }
}

// A face-sized sheet of 48 markers, 20 mm apart, curved like a face (x across, y up, z out).
std::vector<Eigen::Vector3d> FaceSheet() {
  std::vector<Eigen::Vector3d> sheet;
  for (int row = 0; row < 8; ++row) {
    for (int column = 0; column < 6; ++column) {
      const double x = -50.0 + 20.0 * column, y = -80.0 + 20.0 * row;
      sheet.push_back({x, y, -0.006 * x * x - 0.002 * y * y});
    }
  }
  return sheet;
}

TEST(AlignStatisticOverlapping, TakesTheMomentsOfWhatBothCloudsHold) {
  // A head turned away: the cameras reconstruct the markers of one side of the face (x > 0), and
  // four false points lie 150-400 mm off it; Eq. 2's guess is 7 deg and 8 mm off the truth.
  const std::vector<Eigen::Vector3d> p = FaceSheet();
  const Rigid3 truth =
      Rigid3::FromRotationVector(Eigen::Vector3d(2.8, 0.1, -0.9), Eigen::Vector3d(-60, 13, 768));
  std::vector<Eigen::Vector3d> q;
  for (const Eigen::Vector3d& point : p) {
    if (point.x() > 0) q.push_back(truth * point);
  }
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(150, 20, 0), Eigen::Vector3d(-30, 200, 40), Eigen::Vector3d(0, -60, 400),
        Eigen::Vector3d(120, 120, -150)}) {
    q.push_back(truth.translation + offset);
  }
  const Rigid3 guess = truth * Rigid3::FromRotationVector(Eigen::Vector3d(0.0, 0.122, 0.0),
                                                          Eigen::Vector3d(5, -4, 5));
  ASSERT_GT(RotationAngleBetween(guess.RotationQuaternion(), truth.RotationQuaternion()),
            6.9 * M_PI / 180);
  const StatisticAlignment whole = AlignStatisticNear(p, q, guess);
  ASSERT_TRUE(whole.ok()) << whole.message;
  // The moments of every marker against every point: tens of degrees off (72 here).
  EXPECT_GT(RotationAngleBetween(whole.q_from_p.RotationQuaternion(), truth.RotationQuaternion()),
            20 * M_PI / 180);
  // Markers 20 mm apart, the guess some 10 mm off at the sheet's edge: the overlap of 15 mm
  // takes exactly the side both hold, whose moments give the pose exactly.
  const StatisticAlignment overlapping = AlignStatisticOverlapping(p, q, guess, 15.0);
  ASSERT_TRUE(overlapping.ok()) << overlapping.message;
  EXPECT_LT((overlapping.q_from_p.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((overlapping.q_from_p.translation - truth.translation).norm(), 1e-8);

  EXPECT_THROW(AlignStatisticOverlapping(p, q, guess, 0.0), Error);
  EXPECT_EQ(AlignStatisticOverlapping(p, q, guess, 1e-3).status, AlignmentStatus::kTooFewPoints);
}

TEST(AlignStatistic, ReportsEqualMoments) {
  // A regular octagon in the x-y plane with points above and below: two equal moments.
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k < 8; ++k) {
    const double angle = k * M_PI / 4;
    p.push_back({50 * std::cos(angle), 50 * std::sin(angle), 10.0});
    p.push_back({50 * std::cos(angle), 50 * std::sin(angle), -10.0});
  }
  const StatisticAlignment result = AlignStatistic(p, p);
  EXPECT_EQ(result.status, AlignmentStatus::kDegenerate);
  EXPECT_LT(result.relative_moment_gap, 1e-9);
  EXPECT_FALSE(result.message.empty());

  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_EQ(AlignStatistic(three, three).status, AlignmentStatus::kTooFewPoints);

  StatisticAlignmentOptions bad;
  bad.min_relative_moment_gap = -1;
  EXPECT_THROW(bad.Check(), Error);
}

}  // namespace
}  // namespace facecap
