#pragma once

// Exact bounded linear least squares, minimise |W^(1/2) (A x - b)|^2 subject to l <= x <= u,
// for a design matrix A that stays the same over many solves (the muscle solve of NOTES.md 5.1:
// the same displacement basis every frame, a new target every frame).
//
// Written here rather than handed to Ceres: the problem is a small strictly convex QP whose
// exact solution a primal active-set method reaches in a handful of Cholesky solves of at most
// n x n (n ~ 20), on the normal matrix A^T A computed once. Ceres' bounded trust-region solve
// is iterative, costs far more per solve (bench/solver_bench.cc), and with active bounds stops
// short of the optimum (its projected step, ceres-solver issue #187; see the tests).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>

namespace facecap {

struct BoundedLeastSquaresOptions {
  // Upper bound on subproblem solves (each one Cholesky factorisation); the method terminates
  // in finitely many, typically a few more than the number of bounds that change.
  int max_iterations = 200;

  void Check() const;  // Throws facecap::Error (kBadInput) when a value is out of range.
};

enum class BoundedLeastSquaresStatus {
  kSolved,
  kRankDeficient,  // The (weighted) design matrix lost column rank, e.g. too few rows seen.
  kMaxIterations,  // Stopped by max_iterations; the solution is feasible but not optimal.
};

struct BoundedLeastSquaresSummary {
  BoundedLeastSquaresStatus status = BoundedLeastSquaresStatus::kSolved;
  std::string message;
  Eigen::VectorXd solution;
  double squared_residual = 0.0;  // |W^(1/2) (A x - b)|^2.
  int iterations = 0;             // Subproblem solves.
  int active_bounds = 0;          // Components at a bound.
  // Largest violation of the KKT conditions with gradient g = A^T W (A x - b): |g_i| for a free
  // component, max(0, g_i) at an upper bound, max(0, -g_i) at a lower bound, and any bound
  // violation. Zero at the exact optimum, up to rounding.
  double kkt_residual = 0.0;

  bool ok() const { return status == BoundedLeastSquaresStatus::kSolved; }
};

// The normal equations of one choice of row weights, H = A^T W A, and H's Cholesky factor: all
// of a solve that does not depend on the target. Solves of several targets under the same
// weights (the steps of a chord iteration) share one. Made by BoundedLeastSquares::Weigh.
struct BoundedLeastSquaresWeights {
  Eigen::VectorXd row_weights;  // W's diagonal.
  // H and its factor when W is not I; without them H is the solver's own A^T A, factorised
  // once.
  Eigen::MatrixXd normal;
  std::optional<Eigen::LLT<Eigen::MatrixXd>> factor;
  bool full_rank = true;  // H is positive definite to kMinReciprocalCondition.
};

class BoundedLeastSquares {
 public:
  // Precomputes A^T A. Throws facecap::Error (kBadInput) when sizes disagree, a bound is not
  // finite or lower > upper, or A does not have full column rank.
  BoundedLeastSquares(Eigen::MatrixXd design, Eigen::VectorXd lower, Eigen::VectorXd upper,
                      const BoundedLeastSquaresOptions& options = {});

  // Primal active-set method (Lawson-Hanson BVLS family on the normal equations): solve the
  // unconstrained problem over the free components, step back to the first bound it crosses
  // and fix that component, repeat; when the free solution is feasible, free the bound
  // component whose multiplier has the wrong sign, until none has. Exact at termination.
  // `row_weights` (empty: all 1; else one >= 0 per row, 0 drops a row) weight the rows;
  // `warm_start` (empty or size n) seeds the active set with its components at a bound, which
  // usually makes a frame's solve one factorisation when the previous frame's active set holds;
  // without it the search starts from the unconstrained optimum clamped to the box.
  // Throws facecap::Error (kBadInput) when sizes disagree.
  BoundedLeastSquaresSummary Solve(const Eigen::VectorXd& target,
                                   std::span<const double> row_weights = {},
                                   std::span<const double> warm_start = {}) const;

  // The same solve under weights made by Weigh (of this solver).
  BoundedLeastSquaresSummary Solve(const Eigen::VectorXd& target,
                                   const BoundedLeastSquaresWeights& weights,
                                   std::span<const double> warm_start = {}) const;

  // The normal equations under `row_weights` (as Solve's). Throws facecap::Error (kBadInput)
  // on a wrong size or a weight that is negative or not finite.
  BoundedLeastSquaresWeights Weigh(std::span<const double> row_weights) const;

  // The same, with H = A^T W A formed by the caller, who knows A's structure (the muscle
  // solve sums per-marker blocks it keeps, a fraction of the cost of the product): `normal`
  // must be that matrix.
  BoundedLeastSquaresWeights Weigh(std::span<const double> row_weights,
                                   Eigen::MatrixXd normal) const;

  int rows() const { return static_cast<int>(design_.rows()); }
  int cols() const { return static_cast<int>(design_.cols()); }
  const Eigen::MatrixXd& design() const { return design_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

 private:
  Eigen::MatrixXd design_;
  Eigen::VectorXd lower_;
  Eigen::VectorXd upper_;
  BoundedLeastSquaresOptions options_;
  // W's diagonal from `row_weights` (as Weigh's), checked.
  Eigen::VectorXd RowWeights(std::span<const double> row_weights) const;
  // `weighted` with its normal matrix set: factorised and checked for rank.
  static BoundedLeastSquaresWeights Factorised(BoundedLeastSquaresWeights weighted);

  Eigen::MatrixXd normal_;                     // A^T A.
  Eigen::LLT<Eigen::MatrixXd> normal_factor_;  // Its Cholesky factor, for the cold start.
};

}  // namespace facecap
