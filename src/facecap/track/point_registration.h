#pragma once

// Registration of the marker template to unlabelled points: iterative closest points in which
// the closest-point step is a one-to-one gated assignment (assignment.h), so two markers never
// share a point, and the pose step is Horn's method (NOTES.md 4.2). Used by the initial stage
// (from the statistic method's first pose) and by Case 3 of the tracker, where the statistic
// pose alone is too coarse to match markers 10 mm apart once points are missing or spurious.

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "facecap/geometry/rigid3.h"

namespace facecap {

struct AssignmentIcpOptions {
  // The gate starts wide, to pull in a coarse first pose, and shrinks by gate_shrink per
  // iteration down to final_gate_mm, the distance within which a point is taken as the marker.
  double initial_gate_mm = 30.0;
  double final_gate_mm = 4.0;
  double gate_shrink = 0.6;
  int max_iterations = 30;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

struct AssignmentIcpResult {
  bool ok = false;
  std::string message;  // Why, when not ok.
  Rigid3 rig_from_face;
  // point_of_marker[m]: index into the points assigned to marker m, or -1.
  std::vector<int> point_of_marker;
  int assigned = 0;
  // RMS distance of the assigned pairs under rig_from_face (mm).
  double rms_residual_mm = 0.0;
  int iterations = 0;
};

// Minimises sum |rig_from_face * positions_in_face[m] - points_in_rig[point_of_marker[m]]|^2
// over the pose and over one-to-one assignments within the gate, from `initial_rig_from_face`.
// Not ok when fewer than 3 markers are assigned or their points are collinear.
AssignmentIcpResult RegisterByAssignment(std::span<const Eigen::Vector3d> positions_in_face,
                                         std::span<const Eigen::Vector3d> points_in_rig,
                                         const Rigid3& initial_rig_from_face,
                                         const AssignmentIcpOptions& options = {});

// Gated one-to-one assignment of predicted marker positions to points: point_of_marker[m] is the
// point within gate_mm of predictions_in_rig[m] that the minimum total squared distance gives it,
// or -1. Markers marked false in `active` (when given) are left unassigned, points marked true
// in `taken` (when given) are not used.
std::vector<int> AssignToPredictions(std::span<const Eigen::Vector3d> predictions_in_rig,
                                     std::span<const Eigen::Vector3d> points_in_rig, double gate_mm,
                                     const std::vector<char>& active = {},
                                     const std::vector<char>& taken = {});

// What the tracker expects besides the markers' predictions (tracker.h).
struct ExpectedClutter {
  // One per marker, or empty: a second prediction; a point's distance to a marker is to the
  // nearer of its two predictions.
  std::span<const Eigen::Vector3d> alternatives_in_rig;
  // Where spurious points are expected: each may take one point within distractor_gate_mm, in
  // the same assignment, so that a marker takes a spurious point only when its own is not
  // nearer. Distractors' own assignments are not returned.
  std::span<const Eigen::Vector3d> distractors_in_rig;
  double distractor_gate_mm = 0;
};
std::vector<int> AssignToPredictions(std::span<const Eigen::Vector3d> predictions_in_rig,
                                     std::span<const Eigen::Vector3d> points_in_rig, double gate_mm,
                                     const std::vector<char>& active,
                                     const std::vector<char>& taken,
                                     const ExpectedClutter& clutter);

}  // namespace facecap
