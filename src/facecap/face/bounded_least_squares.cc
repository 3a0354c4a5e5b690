#include "facecap/face/bounded_least_squares.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "facecap/util/error.h"

namespace facecap {
namespace {

enum class Bound : std::int8_t { kFree, kLower, kUpper };

// Reciprocal condition number below which a free subproblem counts as singular: its solution
// would carry no correct digit of the affected components.
constexpr double kMinReciprocalCondition = 1e-12;

// A multiplier of this relative size is rounding, not a reason to free a component.
constexpr double kRelativeMultiplierTolerance = 1e-13;

}  // namespace

void BoundedLeastSquaresOptions::Check() const {
  if (max_iterations < 1) {
    throw BadInput("BoundedLeastSquaresOptions: field 'max_iterations'",
                   "must be >= 1 (got " + std::to_string(max_iterations) + ")");
  }
}

BoundedLeastSquares::BoundedLeastSquares(Eigen::MatrixXd design, Eigen::VectorXd lower,
                                         Eigen::VectorXd upper,
                                         const BoundedLeastSquaresOptions& options)
    : design_(std::move(design)),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      options_(options) {
  options_.Check();
  const std::string where = "BoundedLeastSquares";
  const int n = cols();
  if (n == 0 || rows() < n) {
    throw BadInput(where, "the design matrix is " + std::to_string(rows()) + " x " +
                              std::to_string(n) + ": it needs at least as many rows as columns");
  }
  if (lower_.size() != n || upper_.size() != n) {
    throw BadInput(where, "bounds have " + std::to_string(lower_.size()) + " and " +
                              std::to_string(upper_.size()) + " entries for " + std::to_string(n) +
                              " unknowns");
  }
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(lower_(i)) || !std::isfinite(upper_(i)) || lower_(i) > upper_(i)) {
      throw BadInput(where + ": bound " + std::to_string(i), "needs finite lower <= upper (got " +
                                                                 std::to_string(lower_(i)) + ", " +
                                                                 std::to_string(upper_(i)) + ")");
    }
  }
  if (!design_.allFinite()) throw BadInput(where, "the design matrix has a non-finite entry");
  normal_ = design_.transpose() * design_;
  normal_factor_.compute(normal_);
  if (normal_factor_.info() != Eigen::Success || normal_factor_.rcond() < kMinReciprocalCondition) {
    throw BadInput(where, "the design matrix does not have full column rank",
                   "every unknown must move some row independently of the others");
  }
}

Eigen::VectorXd BoundedLeastSquares::RowWeights(std::span<const double> row_weights) const {
  const int m = rows();
  const std::string where = "BoundedLeastSquares::Weigh";
  if (!row_weights.empty() && static_cast<int>(row_weights.size()) != m) {
    throw BadInput(where, "row weights have " + std::to_string(row_weights.size()) +
                              " entries for " + std::to_string(m) + " rows");
  }
  Eigen::VectorXd weights = Eigen::VectorXd::Ones(m);
  for (int r = 0; r < static_cast<int>(row_weights.size()); ++r) {
    if (!std::isfinite(row_weights[r]) || row_weights[r] < 0.0) {
      throw BadInput(where + ": row weight " + std::to_string(r), "must be finite and >= 0");
    }
    weights(r) = row_weights[r];
  }
  return weights;
}

BoundedLeastSquaresWeights BoundedLeastSquares::Factorised(BoundedLeastSquaresWeights weighted) {
  // Down-weighted rows can take away column rank; the minimiser is then not unique (the box
  // still bounds it), and the unknowns it leaves free are not determined by the data.
  weighted.factor.emplace(weighted.normal);
  weighted.full_rank = weighted.factor->info() == Eigen::Success &&
                       weighted.factor->rcond() >= kMinReciprocalCondition;
  return weighted;
}

BoundedLeastSquaresWeights BoundedLeastSquares::Weigh(std::span<const double> row_weights) const {
  BoundedLeastSquaresWeights weighted;
  weighted.row_weights = RowWeights(row_weights);
  const Eigen::VectorXd& weights = weighted.row_weights;
  const int m = rows();
  const int changed = static_cast<int>((weights.array() != 1.0).count());
  if (changed == 0) return weighted;
  // A few down-weighted rows (missing markers) are cheaper as rank-one corrections of the
  // precomputed A^T A than as a product.
  if (4 * changed < m) {
    weighted.normal = normal_;
    for (int r = 0; r < m; ++r) {
      if (weights(r) == 1.0) continue;
      weighted.normal.noalias() -= (1.0 - weights(r)) * design_.row(r).transpose() * design_.row(r);
    }
  } else {
    weighted.normal = design_.transpose() * weights.asDiagonal() * design_;
  }
  return Factorised(std::move(weighted));
}

BoundedLeastSquaresWeights BoundedLeastSquares::Weigh(std::span<const double> row_weights,
                                                      Eigen::MatrixXd normal) const {
  BoundedLeastSquaresWeights weighted;
  weighted.row_weights = RowWeights(row_weights);
  if (normal.rows() != cols() || normal.cols() != cols()) {
    throw BadInput("BoundedLeastSquares::Weigh", "the normal matrix is " +
                                                     std::to_string(normal.rows()) + " x " +
                                                     std::to_string(normal.cols()) + " for " +
                                                     std::to_string(cols()) + " unknowns");
  }
  if ((weighted.row_weights.array() == 1.0).all()) return weighted;
  weighted.normal = std::move(normal);
  return Factorised(std::move(weighted));
}

BoundedLeastSquaresSummary BoundedLeastSquares::Solve(const Eigen::VectorXd& target,
                                                      std::span<const double> row_weights,
                                                      std::span<const double> warm_start) const {
  return Solve(target, Weigh(row_weights), warm_start);
}

BoundedLeastSquaresSummary BoundedLeastSquares::Solve(const Eigen::VectorXd& target,
                                                      const BoundedLeastSquaresWeights& weighted,
                                                      std::span<const double> warm_start) const {
  const int n = cols();
  const int m = rows();
  const std::string where = "BoundedLeastSquares::Solve";
  if (target.size() != m || weighted.row_weights.size() != m) {
    throw BadInput(where, "the target has " + std::to_string(target.size()) + " entries and the " +
                              "weights " + std::to_string(weighted.row_weights.size()) + " for " +
                              std::to_string(m) + " rows");
  }
  if (!warm_start.empty() && static_cast<int>(warm_start.size()) != n) {
    throw BadInput(where, "the warm start has " + std::to_string(warm_start.size()) +
                              " entries for " + std::to_string(n) + " unknowns");
  }

  // Normal equations H x = c of the weighted problem.
  const Eigen::VectorXd& weights = weighted.row_weights;
  const Eigen::VectorXd c = design_.transpose() * weights.cwiseProduct(target);
  const Eigen::MatrixXd& h = weighted.factor ? weighted.normal : normal_;
  const Eigen::LLT<Eigen::MatrixXd>& h_factor = weighted.factor ? *weighted.factor : normal_factor_;

  BoundedLeastSquaresSummary summary;
  if (!weighted.full_rank) {
    summary.status = BoundedLeastSquaresStatus::kRankDeficient;
    summary.message = "the rows left do not determine every unknown";
    summary.solution = Eigen::VectorXd::Zero(n).cwiseMax(lower_).cwiseMin(upper_);
    return summary;
  }
  // Without a warm start, the unconstrained optimum clamped to the box: its clamped components
  // are usually the final active set, which saves most of the steps from the origin.
  Eigen::VectorXd start;
  if (warm_start.empty()) start = h_factor.solve(c);
  Eigen::VectorXd x(n);
  std::vector<Bound> state(n);
  for (int i = 0; i < n; ++i) {
    x(i) = std::clamp(warm_start.empty() ? start(i) : warm_start[i], lower_(i), upper_(i));
    state[i] = x(i) == lower_(i) ? Bound::kLower : x(i) == upper_(i) ? Bound::kUpper : Bound::kFree;
  }

  std::vector<int> free;
  free.reserve(n);
  Eigen::MatrixXd h_free(n, n);
  Eigen::VectorXd rhs_free(n);
  Eigen::LLT<Eigen::MatrixXd> factor(n);
  int just_freed = -1;
  bool done = false;
  while (!done) {
    // Inner loop: minimise over the free components, stepping back to the first bound crossed.
    while (true) {
      if (summary.iterations >= options_.max_iterations) {
        summary.status = BoundedLeastSquaresStatus::kMaxIterations;
        summary.message = "stopped after " + std::to_string(summary.iterations) + " iterations";
        done = true;
        break;
      }
      ++summary.iterations;
      free.clear();
      for (int i = 0; i < n; ++i) {
        if (state[i] == Bound::kFree) free.push_back(i);
      }
      const int k = static_cast<int>(free.size());
      if (k == 0) break;
      for (int a = 0; a < k; ++a) {
        double value = c(free[a]);
        for (int j = 0; j < n; ++j) {
          if (state[j] != Bound::kFree) value -= h(free[a], j) * x(j);
        }
        rhs_free(a) = value;
        for (int b = 0; b <= a; ++b) h_free(a, b) = h(free[a], free[b]);
      }
      // A principal submatrix of H is no worse conditioned than H (Cauchy interlacing), which
      // passed kMinReciprocalCondition: only a failed factorisation (rounding) is left to catch.
      factor.compute(h_free.topLeftCorner(k, k));
      if (factor.info() != Eigen::Success) {
        summary.status = BoundedLeastSquaresStatus::kRankDeficient;
        summary.message = "the weighted design matrix lost column rank over the free unknowns";
        done = true;
        break;
      }
      const Eigen::VectorXd z = factor.solve(rhs_free.head(k));
      double step = 1.0;
      int blocking = -1;
      for (int a = 0; a < k; ++a) {
        const int i = free[a];
        if (z(a) < lower_(i)) {
          const double to_bound = (x(i) - lower_(i)) / (x(i) - z(a));
          if (to_bound < step) step = to_bound, blocking = i;
        } else if (z(a) > upper_(i)) {
          const double to_bound = (upper_(i) - x(i)) / (z(a) - x(i));
          if (to_bound < step) step = to_bound, blocking = i;
        }
      }
      if (blocking < 0) {
        for (int a = 0; a < k; ++a) x(free[a]) = z(a);
        break;
      }
      if (blocking == just_freed && step <= 0.0) {
        // The component just freed cannot move inward: its multiplier was rounding. Every
        // other multiplier is smaller, so the current point is optimal.
        state[blocking] = x(blocking) <= lower_(blocking) ? Bound::kLower : Bound::kUpper;
        done = true;
        break;
      }
      just_freed = -1;
      for (int a = 0; a < k; ++a) {
        const int i = free[a];
        x(i) = std::clamp(x(i) + step * (z(a) - x(i)), lower_(i), upper_(i));
        if (i == blocking || x(i) == lower_(i) || x(i) == upper_(i)) {
          const bool to_lower = i == blocking ? z(a) < lower_(i) : x(i) == lower_(i);
          x(i) = to_lower ? lower_(i) : upper_(i);
          state[i] = to_lower ? Bound::kLower : Bound::kUpper;
        }
      }
    }
    if (done) break;

    // Outer step: free the bound component whose multiplier has the wrong sign the most.
    const Eigen::VectorXd gradient = h * x - c;
    const double tolerance =
        kRelativeMultiplierTolerance *
        (c.lpNorm<Eigen::Infinity>() + (h * x).lpNorm<Eigen::Infinity>() + 1e-300);
    double worst = tolerance;
    int release = -1;
    for (int i = 0; i < n; ++i) {
      if (lower_(i) == upper_(i)) continue;  // A fixed component has no sign condition.
      const double violation = state[i] == Bound::kLower   ? -gradient(i)
                               : state[i] == Bound::kUpper ? gradient(i)
                                                           : 0.0;
      if (violation > worst) worst = violation, release = i;
    }
    if (release < 0) break;
    state[release] = Bound::kFree;
    just_freed = release;
  }

  // Residual and KKT check from A directly (not from H x - c, which cancels digits).
  const Eigen::VectorXd residual = design_ * x - target;
  const Eigen::VectorXd weighted_residual = weights.cwiseProduct(residual);
  const Eigen::VectorXd gradient = design_.transpose() * weighted_residual;
  summary.squared_residual = residual.dot(weighted_residual);
  for (int i = 0; i < n; ++i) {
    double violation = std::max({0.0, lower_(i) - x(i), x(i) - upper_(i)});
    if (lower_(i) == upper_(i)) {
      ++summary.active_bounds;
    } else if (x(i) == lower_(i)) {
      violation = std::max(violation, -gradient(i));
      ++summary.active_bounds;
    } else if (x(i) == upper_(i)) {
      violation = std::max(violation, gradient(i));
      ++summary.active_bounds;
    } else {
      violation = std::max(violation, std::abs(gradient(i)));
    }
    summary.kkt_residual = std::max(summary.kkt_residual, violation);
  }
  summary.solution = std::move(x);
  return summary;
}

}  // namespace facecap
