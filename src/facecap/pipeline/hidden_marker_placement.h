#pragma once

// Where the face fitted to a frame's markers (the muscle solve, NOTES.md 5.1) places the markers
// that frame did not measure, for the tracker's next prediction (Tracker::SetFittedDisplacements).
//
// Where the seen markers determine the muscles that move a hidden marker, the fit places it
// (within 0.42 mm of its truth, median, on the standard take). Where they do not (the muscles of
// the side of the face turned away from the cameras), the solve holds those muscles only by its
// weak anchor rows (MuscleSolver::Solve): the fit's own place is 4-9 mm off on the standard take,
// and its change since the marker was last measured wanders with them on the noisier stress
// takes. Such a marker is placed where it was last measured, moved by the muscles the seen
// markers determined both then and now (M's columns, Eq. 5: the mouth closing moves a lip the
// cameras no longer see), the others taken as unchanged. The tracker otherwise moves it as its
// neighbours moved, which does not follow a lip: on the standard take mouth_upper_right, hidden
// from frame 95 while the mouth stayed open, was predicted 15 mm from its truth by frame 130 as
// the mouth closed, and came into two cameras' view at frame 122 without being found for 9
// frames. Over the missing markers that two cameras see, the 90th percentile of the predictions'
// error: standard take 5.66 -> 4.42 mm, stress seed 1 6.86 -> 6.08 mm (8.11 mm moved by the
// whole fit's change).

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "facecap/face/muscle_solver.h"

namespace facecap {

class HiddenMarkerPlacement {
 public:
  // `basis`: M of the solve (MarkerBasis: 3 rows per marker, one column per contraction).
  // max_standard_error: PipelineOptions::max_fitted_standard_error.
  HiddenMarkerPlacement(Eigen::MatrixXd basis, double max_standard_error);

  // After a solved frame: the fit's displacement of every marker (3 per marker, face frame,
  // mm), the solve (its contractions and which the seen markers determined), each marker's
  // standard error (MuscleSolverMarkers::marker_standard_error_per_mm) and the displacement the
  // frame measured (nullopt: not measured). Returns per marker: the fit's displacement where its
  // standard error is at most max_standard_error; else, for a marker this frame did not measure
  // but an earlier solved one did, that frame's measured displacement plus M's change of it over
  // the contractions determined in both frames; else nullopt. Throws facecap::Error (kBadInput)
  // when a size disagrees with the basis.
  std::vector<std::optional<Eigen::Vector3d>> Place(
      const Eigen::VectorXd& fitted_displacement_mm, const MuscleSolve& solve,
      std::span<const double> standard_error_per_mm,
      std::span<const std::optional<Eigen::Vector3d>> measured_displacement_mm);

 private:
  // The frame that last measured a marker: its displacement, the contractions and which of
  // them the seen markers determined.
  struct Measured {
    Eigen::Vector3d displacement_mm;
    Eigen::VectorXd contractions;
    std::vector<bool> determined;
  };

  Eigen::MatrixXd basis_;
  double max_standard_error_;
  std::vector<std::optional<Measured>> last_measured_;  // Per marker.
};

}  // namespace facecap
