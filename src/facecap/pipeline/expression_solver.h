#pragma once

// The per-frame expression of the face model from tracked markers (paper section 5): the muscle
// contractions and the mouth opening by the bounded least squares of NOTES.md 5.1 on
// g = face-frame displacements of the markers from their neutral positions and M = MarkerBasis
// of the model, then the eyelid closures from the eye status ratios (NOTES.md 5.2).
//
// Eq. 3 is linear in c; the face the muscles deform in Parke and Waters' code, and in the
// simulator, applies them one after another (NOTES.md 5.1), so that muscles acting together
// move the skin differently from the sum of their single actions. The linear solve then takes
// that difference for contractions of other muscles (labii nasi pressed to its -0.25 bound by a
// smile and an open mouth). With `deformation` kSequential the solve goes on to fit the
// sequential model: the chord method, each step the same bounded least squares with M on
// g - h(c_k), h(c) = sequential(c) - neutral - M c the model's departure from linear at the last
// estimate, until the contractions change by less than `step_tolerance` (that last step moves
// the fitted face along M instead of deforming it again, a second-order difference). Its fixed
// point fits the sequential model exactly when the markers are exact, and each step is one
// warm-started solve of the linear problem, its departure mixed with the step before's
// (Anderson mixing of depth 1) where that fits better. A frame's first step takes the last
// frame's departure h(c_prev) (the face moves little in a frame), which halves the steps; the
// steps of a frame share one weighing of its seen markers, and a frame that sees the markers the
// last one saw reuses its weighing.
//
// The lid markers are left out of the least squares: the eyelids are not columns of M (the
// paper's solve has no eyelids), so a blink would otherwise be explained by the brow and cheek
// muscles. Their closure is read from the ratio d_e'/d_e instead, through the model's own
// ratio-versus-closure curve (sequential deformation, as the simulator closes them).

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "facecap/face/deformation.h"
#include "facecap/face/eye_status.h"
#include "facecap/face/face_model.h"
#include "facecap/face/muscle_solver.h"

namespace facecap {

struct ExpressionSolverOptions {
  MuscleSolverOptions bounds;
  // The deformation the contractions explain the markers by: kLinear is Eq. 3's solve alone.
  DeformMode deformation = DeformMode::kSequential;
  int max_sequential_steps = 20;
  // A marker the fitted face misses by more than this is left out, the worst first, and the
  // face fitted again, for at most max_outlier_markers markers a frame.
  double outlier_residual_mm = 1.5;
  int max_outlier_markers = 3;
  double step_tolerance = 1e-3;  // Largest change of a contraction between two steps.

  void Check() const;  // Throws facecap::Error (kBadInput) when a value is out of range.
};

struct ExpressionFrame {
  // Muscles then the mouth opening (M's columns). residual_rms_mm is that of the deformation
  // fitted; kkt_residual that of the last linear solve.
  MuscleSolve solve;
  int sequential_steps = 0;  // Linear solves after the first (kSequential), in the last fit.
  // Seen markers left out by outlier_residual_mm, the worst first.
  std::vector<int> outlier_markers;
  // What the next frame's solve starts from: the weighing of the markers fitted (reused when it
  // fits the same ones), and the fitted face's departure from Eq. 3's linear model,
  // h(c) = sequential(c) - neutral - M c, 3 per marker (kSequential; else empty).
  std::shared_ptr<const MuscleSolverMarkers> weighed;
  Eigen::VectorXd departure_mm;
  // The fitted face's displacement of every marker, seen or not, 3 per marker (mm, face frame):
  // where the tracker expects the markers it lost (Tracker::SetFittedDisplacements).
  Eigen::VectorXd fitted_displacement_mm;
  // ContractionNames order: muscles, mouth_open, eyelid_left, eyelid_right. NaN where unknown
  // (a failed solve; an eye whose lids are not both tracked).
  Eigen::VectorXd contractions;
};

// The markers the fit of `frame` left out (outlier_markers) that it misses by more than
// `residual_mm`, given the displacements it was fitted to: while the fit explains every other
// marker, such a marker most likely holds another marker's point.
std::vector<int> MarkersFarFromTheFit(const ExpressionFrame& frame,
                                      std::span<const Eigen::Vector3d> displacement_in_face,
                                      double residual_mm);

class ExpressionSolver {
 public:
  // `model` must outlive the solver. Throws facecap::Error (kBadInput) naming the model when M
  // lacks full column rank without the lid markers (a muscle that moves no other marker).
  explicit ExpressionSolver(const FaceModel& model, const ExpressionSolverOptions& options = {});

  // displacement_in_face[m], marker_seen[m]: per layout marker. eye_ratios: d_e'/d_e of the
  // subject's left and right eye, when known. previous: the last frame's solve by this solver
  // (the warm start: its active set, its weighing, its departure from linear), or null.
  ExpressionFrame Solve(std::span<const Eigen::Vector3d> displacement_in_face,
                        std::span<const bool> marker_seen,
                        const std::array<std::optional<double>, 2>& eye_ratios,
                        const ExpressionFrame* previous = nullptr) const;

  // The markers flagged in `unchecked` (lids aside) that the fit of `frame` misses by more than
  // `residual_mm`, given the displacements it was fitted to, where that fit explains every marker
  // it was made for within outlier_residual_mm. A marker measured by a point of two views is
  // unchecked: no reprojection shows an error along their epipolar line (a marker partly hidden,
  // or merged with a neighbour, in one image), and the face the other markers fit places it
  // within a few tenths of a millimetre. Where the fit misses a marker it was made for, the face
  // may lie beyond the model (a mouth opened wider than its basis holds), and none is flagged.
  std::vector<int> UncheckedMarkersOffTheFit(const ExpressionFrame& frame,
                                             std::span<const Eigen::Vector3d> displacement_in_face,
                                             std::span<const char> unchecked,
                                             double residual_mm) const;

  // Eyelid closure (0 open .. 1 closed) whose lid distance ratio is `ratio`, on the model's curve.
  double EyelidClosure(int eye, double ratio) const;

  const std::vector<std::string>& contraction_names() const { return contraction_names_; }
  int marker_count() const { return static_cast<int>(lid_marker_.size()); }

 private:
  // The chord iteration on the sequential model over the `fitted` markers (frame->weighed for
  // them), with `eyelids` (ContractionNames order; NaN unknown) applied last, from the departure
  // of `previous` (else from the linear solve); fills frame->solve and frame->departure_mm, and
  // `model` with the fitted face's marker displacements (3 per marker).
  void FitSequential(const Eigen::VectorXd& g, std::span<const bool> fitted,
                     const Eigen::VectorXd& eyelids, const ExpressionFrame* previous,
                     ExpressionFrame* frame, Eigen::VectorXd* model) const;

  std::vector<std::string> contraction_names_;
  std::vector<bool> lid_marker_;
  ExpressionSolverOptions options_;
  MuscleSolver solver_;
  FaceDeformer deformer_;
  std::vector<Eigen::Vector3d> neutral_markers_;
  int mouth_open_ = 0;
  std::array<int, 2> eyelid_ = {0, 0};
  // Per eye: lid distance ratio at closures 0, 1/(n-1), ..., 1.
  std::array<std::vector<double>, 2> ratio_by_closure_;
};

}  // namespace facecap
