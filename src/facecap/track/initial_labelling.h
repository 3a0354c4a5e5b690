#pragma once

// The initial stage (paper section 2, NOTES.md; issue 8 item 1): on a frame of the neutral face,
// give the reconstructed points the template's marker names with no manual picking. The template
// is registered to the points without known correspondences: the statistic method (NOTES.md
// 4.2) gives a first pose, then ICP with a one-to-one gated assignment (point_registration.h)
// settles pose and labels together. The statistic method's sign choice can go wrong on a face
// whose principal moments lie close, so ICP is run from each of the four proper sign choices.
// The moments also move with missing markers and spurious points (hair, teeth, highlights), so
// ICP is run once more from the largest congruent triangle between the template and the points
// (NOTES.md 4.2, as in Case 2), which a few wrong points do not move. Of these registrations the
// one that labels the most markers (then the smallest residual) is kept.

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "facecap/geometry/congruent_triangles.h"
#include "facecap/geometry/rigid3.h"
#include "facecap/geometry/statistic_alignment.h"
#include "facecap/track/marker_template.h"
#include "facecap/track/point_registration.h"

namespace facecap {

struct InitialLabellingOptions {
  StatisticAlignmentOptions statistic;
  // The congruent-triangle start searches all of the template's markers; its min_support is
  // replaced by half the markers a labelled frame needs (min_labelled_fraction), so a chance
  // congruence among spurious points cannot serve.
  CongruentTriangleOptions triangle = {.max_reference_points = 100, .max_current_points = 160};
  AssignmentIcpOptions icp;
  // A frame is labelled when at least this share of the template's markers get a point...
  double min_labelled_fraction = 0.9;
  // ...at least this many of them rigid (the head pose)...
  int min_rigid_labelled = 4;
  // ...and the RMS distance between the labelled points and the registered template is at most
  // this (mm): the neutral face should match its template to the reconstruction noise.
  double max_rms_residual_mm = 1.5;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

enum class LabellingStatus {
  kLabelled,
  kTooFewPoints,      // Fewer points than markers needed.
  kNoRegistration,    // No start (statistic method, congruent triangle) led ICP to a pose.
  kTooFewLabelled,    // Too few markers (or rigid markers) found a point.
  kResidualTooLarge,  // The template does not fit the points: not a neutral face, or mislabelled.
};

struct InitialLabelling {
  LabellingStatus status = LabellingStatus::kNoRegistration;
  std::string message;  // Why, when not labelled; a one-line account when labelled.
  // point_of_marker[m]: the point labelled with marker m, or -1.
  std::vector<int> point_of_marker;
  int labelled = 0;
  int rigid_labelled = 0;
  // Horn's method on the labelled rigid markers (the face frame, as in truth/head_pose.csv).
  Rigid3 rig_from_face;
  // RMS distance between the labelled points and the template under the registration of all
  // labelled markers, and between the rigid ones and the template under rig_from_face (mm).
  double rms_residual_mm = 0.0;
  double rigid_rms_residual_mm = 0.0;

  bool ok() const { return status == LabellingStatus::kLabelled; }
};

// Labels one frame's points (rig frame) with `layout`'s markers. Preconditions: layout checked
// (MarkerTemplate::Check), options valid. Failure is a status with a message, not an exception.
InitialLabelling LabelInitialFrame(const MarkerTemplate& layout,
                                   std::span<const Eigen::Vector3d> points_in_rig,
                                   const InitialLabellingOptions& options = {});

}  // namespace facecap
