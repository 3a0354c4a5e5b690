#include "facecap/face/bounded_least_squares.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <limits>
#include <random>
#include <vector>

#include "facecap/util/error.h"

namespace facecap {
namespace {

struct Problem {
  Eigen::MatrixXd design;
  Eigen::VectorXd target;
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
};

// A random problem whose unconstrained optimum lies partly outside the box [-0.25, 1], so that
// bounds are active at the solution.
Problem RandomProblem(std::mt19937& rng, int rows, int cols, double spread_lower = -0.8,
                      double spread_upper = 1.6) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> spread(spread_lower, spread_upper);
  Problem problem;
  problem.design = Eigen::MatrixXd::NullaryExpr(rows, cols, [&] { return 3.0 * normal(rng); });
  const Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(cols, [&] { return spread(rng); });
  problem.target =
      problem.design * x + Eigen::VectorXd::NullaryExpr(rows, [&] { return normal(rng); });
  problem.lower = Eigen::VectorXd::Constant(cols, -0.25);
  problem.upper = Eigen::VectorXd::Constant(cols, 1.0);
  return problem;
}

// The KKT conditions evaluated here from A directly, independent of the solver's own report.
double KktViolation(const Problem& problem, const Eigen::VectorXd& x) {
  const Eigen::VectorXd gradient =
      problem.design.transpose() * (problem.design * x - problem.target);
  double violation = 0.0;
  for (int i = 0; i < x.size(); ++i) {
    violation = std::max({violation, problem.lower(i) - x(i), x(i) - problem.upper(i)});
    if (x(i) == problem.lower(i)) {
      violation = std::max(violation, -gradient(i));
    } else if (x(i) == problem.upper(i)) {
      violation = std::max(violation, gradient(i));
    } else {
      violation = std::max(violation, std::abs(gradient(i)));
    }
  }
  return violation;
}

double Objective(const Problem& problem, const Eigen::VectorXd& x) {
  return (problem.design * x - problem.target).squaredNorm();
}

BoundedLeastSquaresSummary SolveProblem(const Problem& problem) {
  return BoundedLeastSquares(problem.design, problem.lower, problem.upper).Solve(problem.target);
}

TEST(BoundedLeastSquares, UnconstrainedCaseIsTheNormalEquationSolution) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    Problem problem = RandomProblem(rng, 150, 19);
    problem.lower.setConstant(-1e6);
    problem.upper.setConstant(1e6);
    const BoundedLeastSquaresSummary summary = SolveProblem(problem);
    ASSERT_TRUE(summary.ok()) << summary.message;
    const Eigen::VectorXd reference = problem.design.colPivHouseholderQr().solve(problem.target);
    EXPECT_LT((summary.solution - reference).lpNorm<Eigen::Infinity>(), 1e-10);
    EXPECT_EQ(summary.active_bounds, 0);
    EXPECT_EQ(summary.iterations, 1);
  }
}

TEST(BoundedLeastSquares, KktConditionsHoldWithActiveBounds) {
  std::mt19937 rng(2);
  int active = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Problem problem = RandomProblem(rng, 30 + trial % 150, 1 + trial % 24);
    const BoundedLeastSquaresSummary summary = SolveProblem(problem);
    ASSERT_TRUE(summary.ok()) << summary.message;
    EXPECT_LT(KktViolation(problem, summary.solution), 1e-9) << "trial " << trial;
    EXPECT_LT(summary.kkt_residual, 1e-9);
    EXPECT_NEAR(summary.squared_residual, Objective(problem, summary.solution),
                1e-9 * summary.squared_residual);
    active += summary.active_bounds;
  }
  EXPECT_GT(active, 400);  // The bounds do bind: about a third of all components.
}

TEST(BoundedLeastSquares, AgreesWithBruteForceOverAllActiveSets) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 8;
    const Problem problem = RandomProblem(rng, 12 + n, n);
    // Every assignment of each component to lower, upper or free: the free part from its
    // normal equations; among the feasible candidates the one of least objective is the
    // optimum (the optimum's own active set is among them).
    double best = std::numeric_limits<double>::infinity();
    Eigen::VectorXd best_x;
    int assignments = 1;
    for (int i = 0; i < n; ++i) assignments *= 3;
    for (int code = 0; code < assignments; ++code) {
      Eigen::VectorXd x(n);
      std::vector<int> free;
      int rest = code;
      for (int i = 0; i < n; ++i, rest /= 3) {
        if (rest % 3 == 0) x(i) = problem.lower(i);
        if (rest % 3 == 1) x(i) = problem.upper(i);
        if (rest % 3 == 2) free.push_back(i);
      }
      if (!free.empty()) {
        Eigen::MatrixXd a_free(problem.design.rows(), free.size());
        Eigen::VectorXd b_free = problem.target;
        for (int i = 0; i < n; ++i) {
          if (std::find(free.begin(), free.end(), i) == free.end()) {
            b_free -= problem.design.col(i) * x(i);
          }
        }
        for (size_t k = 0; k < free.size(); ++k) a_free.col(k) = problem.design.col(free[k]);
        const Eigen::VectorXd z = a_free.colPivHouseholderQr().solve(b_free);
        for (size_t k = 0; k < free.size(); ++k) x(free[k]) = z(k);
      }
      if ((x.array() < problem.lower.array() - 1e-12).any() ||
          (x.array() > problem.upper.array() + 1e-12).any()) {
        continue;
      }
      const double objective = Objective(problem, x);
      if (objective < best) best = objective, best_x = x;
    }
    const BoundedLeastSquaresSummary summary = SolveProblem(problem);
    ASSERT_TRUE(summary.ok());
    EXPECT_LT((summary.solution - best_x).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
    EXPECT_NEAR(summary.squared_residual, best, 1e-9 * best);
  }
}

struct LinearResidual : ceres::CostFunction {
  LinearResidual(const Eigen::MatrixXd& design, const Eigen::VectorXd& target)
      : design(design), target(target) {
    set_num_residuals(static_cast<int>(design.rows()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(design.cols()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> x(parameters[0], design.cols());
    Eigen::Map<Eigen::VectorXd>(residuals, design.rows()) = design * x - target;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], design.rows(), design.cols()) = design;
    }
    return true;
  }
  Eigen::MatrixXd design;
  Eigen::VectorXd target;
};

// Ceres' bounded trust-region solve of the same problem from `start`; returns its solution.
Eigen::VectorXd SolveWithCeres(const Problem& problem, const Eigen::VectorXd& start) {
  Eigen::VectorXd x = start;
  ceres::Problem ceres_problem;
  ceres_problem.AddResidualBlock(new LinearResidual(problem.design, problem.target), nullptr,
                                 x.data());
  for (int i = 0; i < x.size(); ++i) {
    ceres_problem.SetParameterLowerBound(x.data(), i, problem.lower(i));
    ceres_problem.SetParameterUpperBound(x.data(), i, problem.upper(i));
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 500;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &ceres_problem, &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  return x;
}

TEST(BoundedLeastSquares, AgreesWithCeresWithBounds) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 5; ++trial) {
    // Bounds given to both solvers; the optimum lies inside them, where Ceres converges.
    const Problem problem = RandomProblem(rng, 150, 19, -0.2, 0.95);
    const BoundedLeastSquaresSummary summary = SolveProblem(problem);
    ASSERT_TRUE(summary.ok());
    ASSERT_EQ(summary.active_bounds, 0);
    const Eigen::VectorXd x = SolveWithCeres(problem, Eigen::VectorXd::Zero(19));
    EXPECT_LT((summary.solution - x).lpNorm<Eigen::Infinity>(), 1e-8) << "trial " << trial;
  }
}

TEST(BoundedLeastSquares, NeverWorseThanCeresWhenBoundsAreActive) {
  // With active bounds Ceres 2.1's projected trust-region step stalls short of the optimum
  // (ceres-solver issue #187: its KKT violation stays in the tens here), so it serves as a
  // bound, not as the reference: our solution, which satisfies KKT (a certificate of the
  // global optimum of this strictly convex problem), is never worse, and Ceres started there
  // finds nothing better.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const Problem problem = RandomProblem(rng, 150, 19);
    const BoundedLeastSquaresSummary summary = SolveProblem(problem);
    ASSERT_TRUE(summary.ok());
    ASSERT_GT(summary.active_bounds, 2);
    EXPECT_LT(KktViolation(problem, summary.solution), 1e-9);
    const Eigen::VectorXd from_zero = SolveWithCeres(problem, Eigen::VectorXd::Zero(19));
    EXPECT_LE(summary.squared_residual, Objective(problem, from_zero) * (1 + 1e-12));
    const Eigen::VectorXd from_ours = SolveWithCeres(problem, summary.solution);
    EXPECT_GE(Objective(problem, from_ours), summary.squared_residual * (1 - 1e-12));
    EXPECT_LT((from_ours - summary.solution).lpNorm<Eigen::Infinity>(), 1e-6);
  }
}

TEST(BoundedLeastSquares, RowWeightsEqualScaledAndDroppedRows) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Problem problem = RandomProblem(rng, 90, 12);
    std::vector<double> weights(90);
    Problem scaled = problem;
    for (int r = 0; r < 90; ++r) {
      // Mostly 1 (the rank-one correction path) or mostly varied (the product path).
      weights[r] = (trial % 2 == 0 && r % 9 != 0) ? 1.0 : (r % 5 == 0 ? 0.0 : unit(rng));
      scaled.design.row(r) *= std::sqrt(weights[r]);
      scaled.target(r) *= std::sqrt(weights[r]);
    }
    const BoundedLeastSquaresSummary weighted =
        BoundedLeastSquares(problem.design, problem.lower, problem.upper)
            .Solve(problem.target, weights);
    const BoundedLeastSquaresSummary reference = SolveProblem(scaled);
    ASSERT_TRUE(weighted.ok() && reference.ok());
    EXPECT_LT((weighted.solution - reference.solution).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_NEAR(weighted.squared_residual, reference.squared_residual,
                1e-9 * reference.squared_residual);
    EXPECT_LT(KktViolation(scaled, weighted.solution), 1e-9);
  }
}

TEST(BoundedLeastSquares, OneWeighingServesEveryTarget) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Problem problem = RandomProblem(rng, 90, 12);
  const BoundedLeastSquares solver(problem.design, problem.lower, problem.upper);
  std::vector<double> weights(90);
  for (int r = 0; r < 90; ++r) weights[r] = r % 7 == 0 ? 0.0 : unit(rng);
  const BoundedLeastSquaresWeights weighed = solver.Weigh(weights);
  ASSERT_TRUE(weighed.full_rank);
  for (int target = 0; target < 3; ++target) {
    // Each target against the solve of its own rows scaled by the weights' square roots.
    Problem scaled = problem;
    scaled.target = RandomProblem(rng, 90, 12).target;
    const Eigen::VectorXd unscaled = scaled.target;
    for (int r = 0; r < 90; ++r) {
      scaled.design.row(r) *= std::sqrt(weights[r]);
      scaled.target(r) *= std::sqrt(weights[r]);
    }
    const BoundedLeastSquaresSummary shared = solver.Solve(unscaled, weighed);
    const BoundedLeastSquaresSummary reference = SolveProblem(scaled);
    ASSERT_TRUE(shared.ok() && reference.ok());
    EXPECT_LT((shared.solution - reference.solution).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_LT(KktViolation(scaled, shared.solution), 1e-9);
  }
}

// A caller that forms A^T W A itself (the muscle solve, from per-marker blocks) gets the solve of
// the kept rows alone; a normal matrix of the wrong size is refused.
TEST(BoundedLeastSquares, TheCallersNormalMatrixServesAsTheWeighing) {
  std::mt19937 rng(12);
  const Problem problem = RandomProblem(rng, 90, 12);
  const BoundedLeastSquares solver(problem.design, problem.lower, problem.upper);
  std::vector<double> weights(90);
  Problem kept = problem;
  kept.design.resize(0, 12);
  kept.target.resize(0);
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(12, 12);
  for (int r = 0; r < 90; ++r) {
    weights[r] = r % 5 == 1 ? 0.0 : 1.0;
    if (weights[r] == 0.0) continue;
    normal += problem.design.row(r).transpose() * problem.design.row(r);
    kept.design.conservativeResize(kept.design.rows() + 1, Eigen::NoChange);
    kept.design.bottomRows<1>() = problem.design.row(r);
    kept.target.conservativeResize(kept.target.size() + 1);
    kept.target(kept.target.size() - 1) = problem.target(r);
  }
  const BoundedLeastSquaresWeights weighed = solver.Weigh(weights, normal);
  ASSERT_TRUE(weighed.full_rank);
  const BoundedLeastSquaresSummary shared = solver.Solve(problem.target, weighed);
  const BoundedLeastSquaresSummary reference = SolveProblem(kept);
  ASSERT_TRUE(shared.ok() && reference.ok());
  EXPECT_GT(shared.active_bounds, 0);
  EXPECT_LT((shared.solution - reference.solution).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT(KktViolation(kept, shared.solution), 1e-9);
  EXPECT_THROW(solver.Weigh(weights, Eigen::MatrixXd::Identity(11, 11)), Error);
}

TEST(BoundedLeastSquares, WarmStartGivesTheSameSolutionInOneSolve) {
  std::mt19937 rng(6);
  std::normal_distribution<double> small(0.0, 0.01);
  const Problem problem = RandomProblem(rng, 150, 19);
  const BoundedLeastSquares solver(problem.design, problem.lower, problem.upper);
  const BoundedLeastSquaresSummary cold = solver.Solve(problem.target);
  ASSERT_TRUE(cold.ok());
  ASSERT_GT(cold.iterations, 1);
  // The next frame: a slightly different target, the same active set.
  Eigen::VectorXd next = problem.target;
  for (int r = 0; r < next.size(); ++r) next(r) += small(rng);
  const std::vector<double> previous(cold.solution.data(), cold.solution.data() + 19);
  const BoundedLeastSquaresSummary warm = solver.Solve(next, std::span<const double>(), previous);
  const BoundedLeastSquaresSummary reference = solver.Solve(next);
  ASSERT_TRUE(warm.ok() && reference.ok());
  EXPECT_LT((warm.solution - reference.solution).lpNorm<Eigen::Infinity>(), 1e-10);
  EXPECT_EQ(warm.iterations, 1);
  EXPECT_GT(reference.iterations, 1);
}

TEST(BoundedLeastSquares, FixedComponentsAndReportedFailures) {
  std::mt19937 rng(7);
  Problem problem = RandomProblem(rng, 40, 6);
  problem.lower(2) = problem.upper(2) = 0.3;  // Fixed.
  const BoundedLeastSquaresSummary summary = SolveProblem(problem);
  ASSERT_TRUE(summary.ok());
  EXPECT_EQ(summary.solution(2), 0.3);
  // Optimal for the other five components: the problem with component 2's part moved into the
  // target (its own column zeroed, so it has no sign condition) satisfies KKT.
  Problem reduced = problem;
  reduced.target -= problem.design.col(2) * 0.3;
  reduced.design.col(2).setZero();
  EXPECT_LT(KktViolation(reduced, summary.solution), 1e-9);

  // Only 3 rows left for 6 unknowns: rank deficient, reported.
  std::vector<double> weights(40, 0.0);
  weights[0] = weights[1] = weights[2] = 1.0;
  const BoundedLeastSquares solver(problem.design, problem.lower, problem.upper);
  EXPECT_EQ(solver.Solve(problem.target, weights).status,
            BoundedLeastSquaresStatus::kRankDeficient);

  EXPECT_THROW(solver.Solve(Eigen::VectorXd::Zero(3)), Error);
  Eigen::MatrixXd rank_deficient = problem.design;
  rank_deficient.col(1) = rank_deficient.col(0);
  EXPECT_THROW(BoundedLeastSquares(rank_deficient, problem.lower, problem.upper), Error);
  EXPECT_THROW(BoundedLeastSquares(problem.design, problem.upper, problem.lower), Error);
}

}  // namespace
}  // namespace facecap
