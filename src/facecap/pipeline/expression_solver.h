#pragma once

// The per-frame expression of the face model from tracked markers (paper section 5): the muscle
// contractions and the mouth opening by the bounded least squares of NOTES.md 5.1 on
// g = face-frame displacements of the markers from their neutral positions and M = MarkerBasis
// of the model, then the eyelid closures from the eye status ratios (NOTES.md 5.2).
//
// The lid markers are left out of the least squares: the eyelids are not columns of M (the
// paper's solve has no eyelids), so a blink would otherwise be explained by the brow and cheek
// muscles. Their closure is read from the ratio d_e'/d_e instead, through the model's own
// ratio-versus-closure curve (sequential deformation, as the simulator closes them).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "facecap/face/eye_status.h"
#include "facecap/face/face_model.h"
#include "facecap/face/muscle_solver.h"

namespace facecap {

struct ExpressionFrame {
  MuscleSolve solve;  // Muscles then the mouth opening (M's columns).
  // ContractionNames order: muscles, mouth_open, eyelid_left, eyelid_right. NaN where unknown
  // (a failed solve; an eye whose lids are not both tracked).
  Eigen::VectorXd contractions;
};

class ExpressionSolver {
 public:
  // Throws facecap::Error (kBadInput) naming the model when M lacks full column rank without
  // the lid markers (a muscle that moves no other marker).
  explicit ExpressionSolver(const FaceModel& model, const MuscleSolverOptions& options = {});

  // displacement_in_face[m], marker_seen[m]: per layout marker. eye_ratios: d_e'/d_e of the
  // subject's left and right eye, when known. previous: the last frame's solve (warm start), or
  // empty.
  ExpressionFrame Solve(std::span<const Eigen::Vector3d> displacement_in_face,
                        std::span<const bool> marker_seen,
                        const std::array<std::optional<double>, 2>& eye_ratios,
                        std::span<const double> previous = {}) const;

  // Eyelid closure (0 open .. 1 closed) whose lid distance ratio is `ratio`, on the model's curve.
  double EyelidClosure(int eye, double ratio) const;

  const std::vector<std::string>& contraction_names() const { return contraction_names_; }
  int marker_count() const { return static_cast<int>(lid_marker_.size()); }

 private:
  std::vector<std::string> contraction_names_;
  std::vector<bool> lid_marker_;
  MuscleSolver solver_;
  int mouth_open_ = 0;
  std::array<int, 2> eyelid_ = {0, 0};
  // Per eye: lid distance ratio at closures 0, 1/(n-1), ..., 1.
  std::array<std::vector<double>, 2> ratio_by_closure_;
};

}  // namespace facecap
