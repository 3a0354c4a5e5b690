#pragma once

// The per-frame muscle solve of NOTES.md 5.1 (Eqs. 3-5): the contractions c that best explain
// the markers' displacements g from the neutral face (head pose removed, face frame), g = M c,
// within the paper's bounds -0.25 <= c_j <= 1 for the muscles and -0.01 <= c <= 1 for the
// mouth opening.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "facecap/face/bounded_least_squares.h"

namespace facecap {

struct MuscleSolverOptions {
  double muscle_lower = -0.25;
  double muscle_upper = 1.0;
  double mouth_opening_lower = -0.01;
  double mouth_opening_upper = 1.0;
  int max_iterations = 200;
  // A contraction counts as determined by the seen markers when its standard error is at most
  // this, in contraction per millimetre of marker noise: with every marker of the default face
  // seen the largest is 0.26; a muscle whose one telling marker is hidden, and that only moves
  // the others by a fifth as much, reaches 1 and more.
  double max_standard_error_per_mm = 0.75;

  void Check() const;  // Throws facecap::Error (kBadInput) when a value is out of range.
};

struct MuscleSolve {
  BoundedLeastSquaresStatus status = BoundedLeastSquaresStatus::kSolved;
  std::string message;
  Eigen::VectorXd contractions;  // One per muscle, the mouth opening last.
  double residual_rms_mm = 0.0;  // sqrt(sum over seen markers |M_i c - g_i|^2 / markers seen).
  int markers_seen = 0;
  int iterations = 0;
  double kkt_residual = 0.0;  // As BoundedLeastSquaresSummary::kkt_residual, in mm^2.
  // The seen markers did not determine every muscle: those they do not were held near the
  // previous frame's contractions (see MuscleSolver::Solve).
  bool anchored = false;
  // Per contraction: the standard error of the unconstrained least squares over the seen
  // markers, sqrt([(M_s^T M_s + 0.01^2 I)^-1]_jj) (contraction per mm of isotropic marker noise;
  // the anchor rows' 0.01 mm only tell when a muscle moves no seen marker: it reads 100), and
  // whether it is at most MuscleSolverOptions::max_standard_error_per_mm.
  std::vector<double> standard_error_per_mm;
  std::vector<bool> determined;

  bool ok() const { return status == BoundedLeastSquaresStatus::kSolved; }
};

// What every solve over one set of seen markers shares: the weighted normal equations (and those
// with the anchor rows, where the seen markers leave a muscle undetermined) and the standard
// errors. Made by MuscleSolver::Weigh; refits with new targets (the sequential fit's steps)
// share one.
struct MuscleSolverMarkers {
  std::vector<bool> marker_seen;  // Per marker: those it was made for.
  int markers_seen = 0;
  BoundedLeastSquaresWeights weights;
  std::optional<BoundedLeastSquaresWeights> anchored_weights;  // When `weights` lacks rank.
  std::vector<double> standard_error_per_mm;                   // As MuscleSolve's.
  std::vector<bool> determined;
  // Per marker, seen or not: the standard error of the fitted displacement M_i c, the root of
  // trace(M_i N^-1 M_i^T) with N the normal matrix above (mm per mm of isotropic marker noise):
  // how well the seen markers place a hidden one through the muscles.
  std::vector<double> marker_standard_error_per_mm;
};

class MuscleSolver {
 public:
  // `displacement_basis` is M: 3 rows per marker (x, y, z in the face frame, marker after
  // marker), one column per muscle with the mouth opening last; column j holds b_ij m_ij, the
  // displacement (mm) that unit contraction of muscle j gives each marker. Throws
  // facecap::Error (kBadInput) when the row count is not a multiple of 3, there are fewer than
  // two columns, or M lacks full column rank (a muscle that moves no marker).
  explicit MuscleSolver(Eigen::MatrixXd displacement_basis,
                        const MuscleSolverOptions& options = {});

  // Solves min |M c - g|^2 over the seen markers within the bounds (NOTES.md 5.1), exactly.
  // `displacements_mm` is g, laid out as M's rows; `marker_seen` (empty: all seen) drops the
  // markers not seen this frame; `previous_contractions` (empty or one per column) warm-starts
  // the active set. When the seen markers do not determine every muscle, the problem gains one
  // row per contraction, 0.01 mm x (c_j - previous c_j) (the neutral 0 without a previous
  // frame), which holds the undetermined ones and barely moves the others; the result says
  // `anchored`. No marker seen at all gives status kRankDeficient, not an exception.
  // Throws facecap::Error (kBadInput) on wrong sizes.
  MuscleSolve Solve(const Eigen::VectorXd& displacements_mm, std::span<const bool> marker_seen = {},
                    std::span<const double> previous_contractions = {}) const;

  // The same solve over the markers `seen` was made for (by Weigh of this solver).
  MuscleSolve Solve(const Eigen::VectorXd& displacements_mm, const MuscleSolverMarkers& seen,
                    std::span<const double> previous_contractions = {}) const;

  // What the solves over `marker_seen` (as Solve's) share. Throws facecap::Error (kBadInput) on
  // a wrong size.
  MuscleSolverMarkers Weigh(std::span<const bool> marker_seen) const;

  int markers() const { return static_cast<int>(solver_.rows()) / 3; }
  int contractions() const { return solver_.cols(); }
  const BoundedLeastSquares& solver() const { return solver_; }

 private:
  // M_s^T M_s over the markers seen->marker_seen holds.
  Eigen::MatrixXd SeenNormal(const MuscleSolverMarkers& seen) const;
  // Fills seen->standard_error_per_mm, seen->determined and seen->marker_standard_error_per_mm
  // from `normal_with_anchor`, M_s^T M_s + 0.01^2 I.
  void StandardErrors(const Eigen::MatrixXd& normal_with_anchor, MuscleSolverMarkers* seen) const;

  BoundedLeastSquares anchored_solver_;  // [M; 0.01 I]: the rank-deficient frames.
  BoundedLeastSquares solver_;
  double max_standard_error_per_mm_;  // MuscleSolverOptions::max_standard_error_per_mm.
  // Column i: the upper triangle of marker i's M_i^T M_i, row by row. A set of seen markers'
  // normal matrix is the sum of their columns, and a marker's standard error trace(M_i N^-1
  // M_i^T) the dot product of its column with N^-1's upper triangle (off the diagonal doubled):
  // a product of a few thousand terms each, where M_s^T M_s and the product through all of M
  // would take tens of thousands.
  Eigen::MatrixXd marker_normals_;
};

}  // namespace facecap
