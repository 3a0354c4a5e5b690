#pragma once

// The tracker's head pose (Horn's method on the triangulated rigid markers, NOTES.md 4.2)
// refined against the rigid markers' detections in every image (camera/rigid_pose_refinement.h).
// A turned head shows its far temple to one camera only: that marker gives no 3-D point and no
// say in a 3-D fit, yet its image fixes the rotation about the vertical axis better than any
// other. On the standard take the head pose's error with six rigid points is twice that with
// seven.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "facecap/camera/rig.h"
#include "facecap/camera/rigid_pose_refinement.h"
#include "facecap/recon/reconstruction.h"
#include "facecap/track/tracker.h"

namespace facecap {

struct HeadPoseRefinementOptions {
  bool enabled = true;
  // A rigid marker without a 3-D point takes a camera's detection that no point used, nearest
  // its projection under the tracker's pose within association_px, when no other such
  // detection lies within ambiguity_px.
  double association_px = 1.5;
  double ambiguity_px = 4.0;
  // A refinement that moves the pose further than this from the tracker's is not trusted.
  double max_rotation_change_deg = 1.0;
  double max_translation_change_mm = 3.0;
  RigidPoseRefinementOptions refinement;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

// Refines `frame`'s pose (labelled, from `tracker`'s Evaluate on `reconstruction`'s points,
// whose views index `pixels`; used_by_points[camera][detection] is 1 for a detection in some
// point's views) and re-expresses the frame under it (Tracker::Repose). Returns the number of
// image observations used, 0 when the pose was left as it was.
int RefineHeadPoseInImages(const Rig& rig, const Tracker& tracker,
                           const FrameReconstruction& reconstruction,
                           std::span<const std::vector<Eigen::Vector2d>> pixels,
                           std::span<const std::vector<char>> used_by_points,
                           const HeadPoseRefinementOptions& options, TrackedFrame* frame);

}  // namespace facecap
