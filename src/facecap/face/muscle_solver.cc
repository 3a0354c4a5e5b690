#include "facecap/face/muscle_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <vector>

#include "facecap/util/error.h"

namespace facecap {
namespace {

// The weight (mm per unit of contraction) of the rows that hold each contraction near its
// anchor when the seen markers leave some undetermined: small beside the millimetres a muscle
// moves its markers, so that the muscles the markers do determine barely feel it.
constexpr double kAnchorWeightMm = 0.01;

// The solver of min |M c - g|^2 within the bounds; `anchored`: of [M; kAnchorWeightMm I].
BoundedLeastSquares MakeSolver(Eigen::MatrixXd basis, const MuscleSolverOptions& options,
                               bool anchored) {
  options.Check();
  const std::string where = "MuscleSolver";
  if (basis.rows() == 0 || basis.rows() % 3 != 0) {
    throw BadInput(where, "the displacement basis has " + std::to_string(basis.rows()) +
                              " rows: it needs 3 per marker");
  }
  if (basis.cols() < 2) {
    throw BadInput(where,
                   "the displacement basis needs a column per muscle and one for the "
                   "mouth opening");
  }
  const int n = static_cast<int>(basis.cols());
  if (anchored) {
    Eigen::MatrixXd with_anchors(basis.rows() + n, n);
    with_anchors << basis, kAnchorWeightMm * Eigen::MatrixXd::Identity(n, n);
    basis = std::move(with_anchors);
  }
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(n, options.muscle_lower);
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(n, options.muscle_upper);
  lower(n - 1) = options.mouth_opening_lower;
  upper(n - 1) = options.mouth_opening_upper;
  BoundedLeastSquaresOptions solver_options;
  solver_options.max_iterations = options.max_iterations;
  return BoundedLeastSquares(std::move(basis), std::move(lower), std::move(upper), solver_options);
}

}  // namespace

void MuscleSolverOptions::Check() const {
  const std::string where = "MuscleSolverOptions";
  if (!(muscle_lower <= 0.0 && 0.0 <= muscle_upper) || !std::isfinite(muscle_lower) ||
      !std::isfinite(muscle_upper)) {
    throw BadInput(where + ": fields 'muscle_lower', 'muscle_upper'",
                   "need finite lower <= 0 <= upper (the neutral face, c = 0, is feasible)");
  }
  if (!(mouth_opening_lower <= 0.0 && 0.0 <= mouth_opening_upper) ||
      !std::isfinite(mouth_opening_lower) || !std::isfinite(mouth_opening_upper)) {
    throw BadInput(where + ": fields 'mouth_opening_lower', 'mouth_opening_upper'",
                   "need finite lower <= 0 <= upper (the neutral face, c = 0, is feasible)");
  }
  if (max_iterations < 1) throw BadInput(where + ": field 'max_iterations'", "must be >= 1");
  if (!(max_standard_error_per_mm > 0.0) || !std::isfinite(max_standard_error_per_mm)) {
    throw BadInput(where + ": field 'max_standard_error_per_mm'", "must be a finite number > 0");
  }
}

MuscleSolver::MuscleSolver(Eigen::MatrixXd displacement_basis, const MuscleSolverOptions& options)
    : anchored_solver_(MakeSolver(displacement_basis, options, /*anchored=*/true)),
      solver_(MakeSolver(std::move(displacement_basis), options, /*anchored=*/false)),
      max_standard_error_per_mm_(options.max_standard_error_per_mm) {
  const Eigen::MatrixXd& basis = solver_.design();
  const int n = contractions();
  marker_normals_.resize(n * (n + 1) / 2, markers());
  for (int i = 0; i < markers(); ++i) {
    const Eigen::MatrixXd normal =
        basis.middleRows<3>(3 * i).transpose() * basis.middleRows<3>(3 * i);
    int k = 0;
    for (int a = 0; a < n; ++a) {
      for (int b = a; b < n; ++b) marker_normals_(k++, i) = normal(a, b);
    }
  }
}

Eigen::MatrixXd MuscleSolver::SeenNormal(const MuscleSolverMarkers& seen) const {
  Eigen::VectorXd seen_markers(markers());
  for (int i = 0; i < markers(); ++i) seen_markers(i) = seen.marker_seen[i] ? 1.0 : 0.0;
  const Eigen::VectorXd packed = marker_normals_ * seen_markers;
  const int n = contractions();
  Eigen::MatrixXd normal(n, n);
  int k = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) normal(a, b) = normal(b, a) = packed(k++);
  }
  return normal;
}

void MuscleSolver::StandardErrors(const Eigen::MatrixXd& normal_with_anchor,
                                  MuscleSolverMarkers* seen) const {
  // diag(N^-1) = squared column norms of L^-1, with N = L L^T.
  const Eigen::LLT<Eigen::MatrixXd> factor(normal_with_anchor);
  const int n = contractions();
  Eigen::MatrixXd inverse_factor = Eigen::MatrixXd::Identity(n, n);
  factor.matrixL().solveInPlace(inverse_factor);
  seen->standard_error_per_mm.resize(n);
  seen->determined.resize(n);
  for (int j = 0; j < n; ++j) {
    seen->standard_error_per_mm[j] = inverse_factor.col(j).norm();
    seen->determined[j] = seen->standard_error_per_mm[j] <= max_standard_error_per_mm_;
  }
  // trace(M_i N^-1 M_i^T) = <M_i^T M_i, N^-1>, N^-1 = L^-T L^-1.
  const Eigen::MatrixXd inverse =
      inverse_factor.transpose().triangularView<Eigen::Upper>() * inverse_factor;
  Eigen::VectorXd packed_inverse(n * (n + 1) / 2);
  int k = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) packed_inverse(k++) = (a == b ? 1.0 : 2.0) * inverse(a, b);
  }
  const Eigen::VectorXd variance = marker_normals_.transpose() * packed_inverse;
  seen->marker_standard_error_per_mm.resize(markers());
  for (int i = 0; i < markers(); ++i) {
    seen->marker_standard_error_per_mm[i] = std::sqrt(std::max(0.0, variance(i)));
  }
}

MuscleSolverMarkers MuscleSolver::Weigh(std::span<const bool> marker_seen) const {
  if (!marker_seen.empty() && static_cast<int>(marker_seen.size()) != markers()) {
    throw BadInput("MuscleSolver::Weigh", "marker_seen has " + std::to_string(marker_seen.size()) +
                                              " entries for " + std::to_string(markers()) +
                                              " markers");
  }
  MuscleSolverMarkers seen;
  seen.marker_seen.assign(markers(), true);
  for (size_t i = 0; i < marker_seen.size(); ++i) seen.marker_seen[i] = marker_seen[i];
  Eigen::MatrixXd normal = SeenNormal(seen);
  Eigen::MatrixXd normal_with_anchor = normal;
  normal_with_anchor.diagonal().array() += kAnchorWeightMm * kAnchorWeightMm;
  StandardErrors(normal_with_anchor, &seen);
  std::vector<double> row_weights(solver_.rows());
  for (int i = 0; i < markers(); ++i) {
    seen.markers_seen += seen.marker_seen[i] ? 1 : 0;
    for (int axis = 0; axis < 3; ++axis) row_weights[3 * i + axis] = seen.marker_seen[i] ? 1 : 0;
  }
  seen.weights = solver_.Weigh(row_weights, std::move(normal));
  if (!seen.weights.full_rank && seen.markers_seen > 0) {
    // The anchor rows, weight 1, add 0.01^2 I to the normal matrix.
    row_weights.resize(solver_.rows() + contractions(), 1.0);
    seen.anchored_weights = anchored_solver_.Weigh(row_weights, std::move(normal_with_anchor));
  }
  return seen;
}

MuscleSolve MuscleSolver::Solve(const Eigen::VectorXd& displacements_mm,
                                std::span<const bool> marker_seen,
                                std::span<const double> previous_contractions) const {
  return Solve(displacements_mm, Weigh(marker_seen), previous_contractions);
}

MuscleSolve MuscleSolver::Solve(const Eigen::VectorXd& displacements_mm,
                                const MuscleSolverMarkers& seen,
                                std::span<const double> previous_contractions) const {
  MuscleSolve result;
  result.markers_seen = seen.markers_seen;
  result.determined = seen.determined;
  result.standard_error_per_mm = seen.standard_error_per_mm;
  BoundedLeastSquaresSummary summary;
  if (!seen.anchored_weights) {
    summary = solver_.Solve(displacements_mm, seen.weights, previous_contractions);
  } else {
    // Some muscles move no seen marker (a side of the face out of view): they are held near
    // the previous frame's contractions (else the neutral 0) by the anchor rows, the others
    // solved as before.
    const int n = contractions();
    Eigen::VectorXd anchored_target(solver_.rows() + n);
    anchored_target << displacements_mm, Eigen::VectorXd::Zero(n);
    if (static_cast<int>(previous_contractions.size()) == n) {
      for (int j = 0; j < n; ++j)
        anchored_target(solver_.rows() + j) = kAnchorWeightMm * previous_contractions[j];
    }
    summary =
        anchored_solver_.Solve(anchored_target, *seen.anchored_weights, previous_contractions);
    result.anchored = summary.status == BoundedLeastSquaresStatus::kSolved;
  }
  result.status = summary.status;
  result.message = std::move(summary.message);
  result.contractions = std::move(summary.solution);
  result.iterations = summary.iterations;
  result.kkt_residual = summary.kkt_residual;
  result.residual_rms_mm =
      result.markers_seen > 0 ? std::sqrt(summary.squared_residual / result.markers_seen) : 0.0;
  return result;
}

}  // namespace facecap
