#include "facecap/pipeline/hidden_marker_placement.h"

#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr double kMaxStandardError = 3.0;

// Three markers and two contractions: A (the mouth opening) moves markers 0 and 1, B (a muscle of
// the far side of the face) markers 1 and 2.
Eigen::MatrixXd Basis() {
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(9, 2);
  basis.block<3, 1>(0, 0) = Eigen::Vector3d(0, -1, 0);
  basis.block<3, 1>(3, 0) = Eigen::Vector3d(0, -2, 0);
  basis.block<3, 1>(3, 1) = Eigen::Vector3d(1, 0, 0);
  basis.block<3, 1>(6, 1) = Eigen::Vector3d(0, 0, 1);
  return basis;
}

MuscleSolve Solve(double a, double b, bool a_determined, bool b_determined) {
  MuscleSolve solve;
  solve.contractions = Eigen::Vector2d(a, b);
  solve.determined = {a_determined, b_determined};
  return solve;
}

using Measurements = std::vector<std::optional<Eigen::Vector3d>>;

std::vector<double> Errors(double a, double b, double c) { return {a, b, c}; }

TEST(HiddenMarkerPlacement, MovesAMarkerTheFitDoesNotPlaceByTheMusclesDeterminedSince) {
  HiddenMarkerPlacement placement(Basis(), kMaxStandardError);
  // What the fit's own place is does not matter where its standard error is large.
  const Eigen::VectorXd fitted = Eigen::VectorXd::LinSpaced(9, 1, 9);

  // Frame 1: markers 0 and 1 measured, both contractions determined. Marker 1's measurement is
  // not M c: the sequential face departs from Eq. 5's linear one.
  const Eigen::Vector3d measured_1(0.3, -1.1, 0.05);
  const auto placed_1 =
      placement.Place(fitted, Solve(0.5, 0.2, true, true), Errors(0.5, 0.5, 40),
                      Measurements{Eigen::Vector3d::Zero(), measured_1, std::nullopt});
  ASSERT_EQ(placed_1.size(), 3u);
  ASSERT_TRUE(placed_1[0] && placed_1[1]);
  EXPECT_TRUE(placed_1[1]->isApprox(fitted.segment<3>(3))) << "the fit places what it determines";
  EXPECT_FALSE(placed_1[2]) << "never measured, and the fit does not place it";

  // Frame 2: marker 1 hidden and B undetermined (it wanders: 0.2 -> 0.9); the mouth closes,
  // A 0.5 -> 0.1: marker 1 moves 0.8 mm up, and B's wandering moves it nowhere.
  const Measurements hidden = {Eigen::Vector3d::Zero(), std::nullopt, std::nullopt};
  const auto placed_2 =
      placement.Place(fitted, Solve(0.1, 0.9, true, false), Errors(0.5, 40, 40), hidden);
  ASSERT_TRUE(placed_2[1]);
  EXPECT_NEAR((*placed_2[1] - Eigen::Vector3d(0.3, -0.3, 0.05)).norm(), 0, 1e-12);
  EXPECT_FALSE(placed_2[2]);

  // Frame 3: still hidden, B determined again (0.9, as frame 1 saw 0.2): both changes since the
  // frame that measured it count, A 0.5 -> 0 and B 0.2 -> 0.9.
  const auto placed_3 =
      placement.Place(fitted, Solve(0.0, 0.9, true, true), Errors(0.5, 40, 40), hidden);
  ASSERT_TRUE(placed_3[1]);
  EXPECT_NEAR((*placed_3[1] - Eigen::Vector3d(1.0, -0.1, 0.05)).norm(), 0, 1e-12);

  // A marker measured in the frame itself is the tracker's to predict: nothing placed.
  const auto placed_4 = placement.Place(fitted, Solve(0.0, 0.9, true, true), Errors(0.5, 40, 40),
                                        Measurements{std::nullopt, measured_1, std::nullopt});
  EXPECT_FALSE(placed_4[1]);
  ASSERT_TRUE(placed_4[0]);
  EXPECT_TRUE(placed_4[0]->isApprox(fitted.head<3>()));
}

TEST(HiddenMarkerPlacement, RejectsSizesThatDisagreeWithTheBasis) {
  HiddenMarkerPlacement placement(Basis(), kMaxStandardError);
  const Measurements three(3);
  const std::vector<double> errors(3, 0.0);
  const MuscleSolve solve = Solve(0, 0, true, true);
  EXPECT_THROW(placement.Place(Eigen::VectorXd::Zero(6), solve, errors, three), Error);
  EXPECT_THROW(placement.Place(Eigen::VectorXd::Zero(9), solve, std::vector<double>(2, 0), three),
               Error);
  EXPECT_THROW(placement.Place(Eigen::VectorXd::Zero(9), solve, errors, Measurements(2)), Error);
  MuscleSolve wrong = solve;
  wrong.determined = {true};
  EXPECT_THROW(placement.Place(Eigen::VectorXd::Zero(9), wrong, errors, three), Error);
  EXPECT_NO_THROW(placement.Place(Eigen::VectorXd::Zero(9), solve, errors, three));
}

}  // namespace
}  // namespace facecap
