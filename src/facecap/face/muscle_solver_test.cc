#include "facecap/face/muscle_solver.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>
#include <vector>

#include "facecap/util/error.h"

namespace facecap {
namespace {

// A basis shaped like the face's: 50 markers, 18 muscles each moving the markers near it by a
// few millimetres, and a mouth opening moving the lower half of the markers down.
Eigen::MatrixXd FaceLikeBasis(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const int markers = 50, muscles = 18;
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(3 * markers, muscles + 1);
  for (int j = 0; j < muscles; ++j) {
    for (int i = 0; i < markers; ++i) {
      if ((i + 3 * j) % 7 > 2) continue;  // Each muscle reaches about 40% of the markers.
      for (int axis = 0; axis < 3; ++axis) basis(3 * i + axis, j) = 4.0 * normal(rng);
    }
  }
  for (int i = markers / 2; i < markers; ++i) basis(3 * i + 1, muscles) = -10.0;
  return basis;
}

TEST(MuscleSolver, RecoversContractionsWithinTheBounds) {
  std::mt19937 rng(1);
  const MuscleSolver solver(FaceLikeBasis(rng));
  ASSERT_EQ(solver.markers(), 50);
  ASSERT_EQ(solver.contractions(), 19);
  std::uniform_real_distribution<double> contraction(-0.25, 1.0);
  Eigen::VectorXd truth(19);
  for (int j = 0; j < 18; ++j) truth(j) = contraction(rng);
  truth(18) = 0.4;
  const Eigen::VectorXd displacements = solver.solver().design() * truth;
  const MuscleSolve solve = solver.Solve(displacements);
  ASSERT_TRUE(solve.ok()) << solve.message;
  EXPECT_LT((solve.contractions - truth).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT(solve.residual_rms_mm, 1e-9);
  EXPECT_EQ(solve.markers_seen, 50);
}

TEST(MuscleSolver, AppliesThePapersBoundsAndReportsTheResidual) {
  std::mt19937 rng(2);
  const MuscleSolver solver(FaceLikeBasis(rng));
  // A mouth closing harder than the neutral face (c < -0.01) and one muscle pulled past 1.
  Eigen::VectorXd wanted = Eigen::VectorXd::Zero(19);
  wanted(18) = -0.5;
  wanted(3) = 1.7;
  wanted(5) = -0.9;
  const Eigen::VectorXd displacements = solver.solver().design() * wanted;
  const MuscleSolve solve = solver.Solve(displacements);
  ASSERT_TRUE(solve.ok());
  EXPECT_EQ(solve.contractions(18), -0.01);
  EXPECT_EQ(solve.contractions(3), 1.0);
  EXPECT_EQ(solve.contractions(5), -0.25);
  EXPECT_LT(solve.kkt_residual, 1e-9);
  // The residual per marker, recomputed.
  const Eigen::VectorXd residual = solver.solver().design() * solve.contractions - displacements;
  EXPECT_NEAR(solve.residual_rms_mm, std::sqrt(residual.squaredNorm() / 50), 1e-12);
  EXPECT_GT(solve.residual_rms_mm, 1.0);
}

TEST(MuscleSolver, UnseenMarkersAreLeftOut) {
  std::mt19937 rng(3);
  const Eigen::MatrixXd basis = FaceLikeBasis(rng);
  const MuscleSolver solver(basis);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd displacements = Eigen::VectorXd::NullaryExpr(150, [&] { return normal(rng); });
  std::vector<char> seen_storage(50, 1);
  for (int i = 0; i < 50; i += 6) seen_storage[i] = 0;
  // Unseen markers carry garbage that must not matter.
  for (int i = 0; i < 50; ++i) {
    if (!seen_storage[i]) displacements.segment<3>(3 * i).setConstant(1e6);
  }
  const std::vector<bool> seen(seen_storage.begin(), seen_storage.end());
  bool seen_array[50];
  for (int i = 0; i < 50; ++i) seen_array[i] = seen[i];
  const MuscleSolve solve = solver.Solve(displacements, std::span<const bool>(seen_array, 50));
  ASSERT_TRUE(solve.ok()) << solve.message;

  // Reference: the same solve on the seen markers' rows only.
  std::vector<int> rows;
  for (int i = 0; i < 50; ++i) {
    if (seen[i]) rows.insert(rows.end(), {3 * i, 3 * i + 1, 3 * i + 2});
  }
  Eigen::MatrixXd kept_basis(rows.size(), 19);
  Eigen::VectorXd kept_displacements(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    kept_basis.row(r) = basis.row(rows[r]);
    kept_displacements(r) = displacements(rows[r]);
  }
  const MuscleSolve reference = MuscleSolver(kept_basis).Solve(kept_displacements);
  EXPECT_LT((solve.contractions - reference.contractions).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_NEAR(solve.residual_rms_mm, reference.residual_rms_mm, 1e-9);
  EXPECT_EQ(solve.markers_seen, static_cast<int>(rows.size() / 3));

  // Nothing seen: reported, not thrown.
  bool none[50] = {};
  EXPECT_EQ(solver.Solve(displacements, std::span<const bool>(none, 50)).status,
            BoundedLeastSquaresStatus::kRankDeficient);
}

TEST(MuscleSolver, HoldsTheMusclesNoSeenMarkerDeterminesAtTheirPreviousValues) {
  std::mt19937 rng(5);
  const Eigen::MatrixXd basis = FaceLikeBasis(rng);
  const MuscleSolver solver(basis);
  Eigen::VectorXd truth = Eigen::VectorXd::LinSpaced(19, 0.0, 0.6);
  const Eigen::VectorXd displacements = basis * truth;
  // Hide every marker muscle 4 moves: nothing seen determines it.
  bool seen[50];
  for (int i = 0; i < 50; ++i) seen[i] = basis.block<3, 1>(3 * i, 4).isZero();
  std::vector<double> previous(19, 0.2);
  previous[4] = 0.7;
  const MuscleSolve solve = solver.Solve(displacements, std::span<const bool>(seen, 50), previous);
  ASSERT_TRUE(solve.ok()) << solve.message;
  EXPECT_TRUE(solve.anchored);
  // Muscles that move no seen marker (4, and any sharing its markers) keep their previous
  // values; the others are as the seen markers say, to within what the 0.01 mm rows pull.
  int held = 0;
  for (int j = 0; j < 19; ++j) {
    bool determined = false;
    for (int i = 0; i < 50; ++i) determined |= seen[i] && !basis.block<3, 1>(3 * i, j).isZero();
    EXPECT_EQ(solve.determined[j], determined) << "muscle " << j;
    if (!determined) {
      ++held;
      EXPECT_NEAR(solve.contractions(j), previous[j], 1e-9) << "muscle " << j;
    } else {
      EXPECT_NEAR(solve.contractions(j), truth(j), 1e-3) << "muscle " << j;
    }
  }
  EXPECT_GE(held, 1);
  // With every marker seen the solve is exact and not anchored.
  const MuscleSolve all = solver.Solve(displacements, std::span<const bool>(), previous);
  EXPECT_FALSE(all.anchored);
  EXPECT_LT((all.contractions - truth).lpNorm<Eigen::Infinity>(), 1e-9);
}

// The standard errors are those of the least squares over the seen markers (checked against the
// pseudo-inverse by SVD), and a muscle whose own markers are hidden, leaving only a faint trace
// on the others, is not determined although every column still has some seen rows.
TEST(MuscleSolver, ReportsTheStandardErrorsAndWhatTheSeenMarkersDoNotDetermine) {
  std::mt19937 rng(9);
  Eigen::MatrixXd basis = FaceLikeBasis(rng);
  // Muscle 2 moves its own markers 4 mm, and every other marker 0.05 mm.
  bool own[50];
  for (int i = 0; i < 50; ++i) {
    own[i] = !basis.block<3, 1>(3 * i, 2).isZero();
    if (!own[i]) basis(3 * i, 2) = 0.05;
  }
  const MuscleSolver solver(basis);
  const Eigen::VectorXd displacements = basis * Eigen::VectorXd::Constant(19, 0.3);

  const MuscleSolve all = solver.Solve(displacements);
  const Eigen::MatrixXd pseudo_inverse =
      basis.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV)
          .solve(Eigen::MatrixXd::Identity(basis.rows(), basis.rows()));
  ASSERT_EQ(all.standard_error_per_mm.size(), 19u);
  for (int j = 0; j < 19; ++j) {
    EXPECT_NEAR(all.standard_error_per_mm[j], pseudo_inverse.row(j).norm(), 1e-6) << j;
    EXPECT_TRUE(all.determined[j]) << j;
  }

  bool seen[50];
  for (int i = 0; i < 50; ++i) seen[i] = !own[i];
  const MuscleSolve some = solver.Solve(displacements, std::span<const bool>(seen, 50));
  ASSERT_TRUE(some.ok()) << some.message;
  // Muscles 9 and 16 reach the same markers as 2 (FaceLikeBasis' pattern repeats every 7): they
  // move no seen marker at all.
  EXPECT_GT(some.standard_error_per_mm[9], 50.0);
  EXPECT_FALSE(some.determined[9]);
  EXPECT_GT(some.standard_error_per_mm[2], 1.0);
  EXPECT_LT(some.standard_error_per_mm[2], 50.0) << "muscle 2 still moves seen markers";
  EXPECT_FALSE(some.determined[2]);
  int determined = 0;
  for (int j = 0; j < 19; ++j) determined += some.determined[j] ? 1 : 0;
  EXPECT_GE(determined, 10) << "the muscles the seen markers do tell stay determined";
}

// The fitted displacement of marker i, M_i c with c the least squares over the seen markers, has
// covariance M_i P P^T M_i^T per unit of marker noise, P the pseudo-inverse of M over the seen
// rows (the anchor rows' 0.01 mm aside): the standard error is |M_i P|_F, for hidden markers as
// for seen ones.
TEST(MuscleSolver, TheMarkerStandardErrorIsThatOfTheFittedDisplacement) {
  std::mt19937 rng(13);
  const Eigen::MatrixXd basis = FaceLikeBasis(rng);
  const MuscleSolver solver(basis);
  bool seen[50];
  for (int i = 0; i < 50; ++i) seen[i] = i % 7 != 3;  // Hide a few markers of every muscle.
  const MuscleSolverMarkers weighed = solver.Weigh(std::span<const bool>(seen, 50));
  ASSERT_TRUE(
      std::all_of(weighed.determined.begin(), weighed.determined.end(), [](bool d) { return d; }));
  Eigen::MatrixXd seen_basis = basis;
  for (int i = 0; i < 50; ++i) {
    if (!seen[i]) seen_basis.middleRows<3>(3 * i).setZero();
  }
  const Eigen::MatrixXd pseudo_inverse =
      seen_basis.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV)
          .solve(Eigen::MatrixXd::Identity(basis.rows(), basis.rows()));
  ASSERT_EQ(weighed.marker_standard_error_per_mm.size(), 50u);
  int hidden_checked = 0;
  for (int i = 0; i < 50; ++i) {
    const double expected = (basis.middleRows<3>(3 * i) * pseudo_inverse).norm();
    EXPECT_NEAR(weighed.marker_standard_error_per_mm[i], expected, 1e-5 * std::max(1.0, expected))
        << "marker " << i;
    hidden_checked += !seen[i] && expected > 0 ? 1 : 0;
  }
  EXPECT_GT(hidden_checked, 3);

  // A hidden marker that only undetermined muscles move is not placed at all.
  bool own[50];
  for (int i = 0; i < 50; ++i) own[i] = basis.block<3, 1>(3 * i, 2).isZero();
  const MuscleSolverMarkers without = solver.Weigh(std::span<const bool>(own, 50));
  for (int i = 0; i < 50; ++i) {
    if (!own[i]) {
      EXPECT_GT(without.marker_standard_error_per_mm[i], 50.0) << "marker " << i;
    }
  }
}

TEST(MuscleSolver, RejectsBadInput) {
  EXPECT_THROW(MuscleSolver(Eigen::MatrixXd::Identity(4, 4)), Error);  // Not 3 rows per marker.
  MuscleSolverOptions options;
  options.muscle_lower = 0.1;  // The neutral face would be infeasible.
  EXPECT_THROW(options.Check(), Error);
  std::mt19937 rng(4);
  const MuscleSolver solver(FaceLikeBasis(rng));
  EXPECT_THROW(solver.Solve(Eigen::VectorXd::Zero(10)), Error);
}

}  // namespace
}  // namespace facecap
