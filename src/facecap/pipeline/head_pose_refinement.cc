#include "facecap/pipeline/head_pose_refinement.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "facecap/util/error.h"

namespace facecap {

void HeadPoseRefinementOptions::Check() const {
  const auto fail = [](const char* field, const char* what) {
    throw BadInput(std::string("head pose refinement options: ") + field, what);
  };
  if (!(association_px > 0) || !std::isfinite(association_px))
    fail("association_px", "must be finite and > 0");
  if (!(ambiguity_px >= association_px) || !std::isfinite(ambiguity_px))
    fail("ambiguity_px", "must be finite and >= association_px");
  if (!(max_rotation_change_deg > 0) || !(max_translation_change_mm > 0))
    fail("max_rotation_change_deg", "the change limits must be > 0");
  if (refinement.max_iterations < 1) fail("refinement.max_iterations", "must be at least 1");
  if (!(refinement.noise_px > 0)) fail("refinement.noise_px", "must be > 0");
}

int RefineHeadPoseInImages(const Rig& rig, const Tracker& tracker,
                           const FrameReconstruction& reconstruction,
                           std::span<const std::vector<Eigen::Vector2d>> pixels,
                           std::span<const std::vector<char>> used_by_points,
                           const HeadPoseRefinementOptions& options, TrackedFrame* frame) {
  if (!options.enabled || !frame->labelled || frame->discarded) return 0;
  const int cameras = static_cast<int>(rig.cameras.size());
  if (static_cast<int>(pixels.size()) != cameras ||
      static_cast<int>(used_by_points.size()) != cameras) {
    throw BadInput("head pose refinement", "detections must have one list per camera");
  }

  const std::span<const Eigen::Vector3d> neutral = tracker.neutral_in_face();
  std::vector<RigidPoseObservation> observations;
  for (const int m : tracker.rigid_markers()) {
    const TrackedMarker& marker = frame->markers[m];
    if (marker.state == TrackedMarkerState::kMeasured && marker.point >= 0 &&
        marker.point < static_cast<int>(reconstruction.points.size())) {
      for (const ViewRef& view : reconstruction.ViewsOf(reconstruction.points[marker.point])) {
        observations.push_back({view.camera, neutral[m], pixels[view.camera][view.detection]});
      }
      continue;
    }
    if (marker.valid()) continue;
    // Unseen in 3-D: its image in each camera, if one free detection stands alone there.
    const Eigen::Vector3d in_rig = frame->rig_from_face * neutral[m];
    for (int c = 0; c < cameras; ++c) {
      const std::optional<Eigen::Vector2d> projection = rig.cameras[c].Project(in_rig);
      if (!projection) continue;
      int nearest = -1;
      double nearest_px = std::numeric_limits<double>::infinity(), second_px = nearest_px;
      for (size_t d = 0; d < pixels[c].size(); ++d) {
        if (used_by_points[c][d]) continue;
        const double distance = (pixels[c][d] - *projection).norm();
        if (distance < nearest_px) {
          second_px = nearest_px;
          nearest_px = distance;
          nearest = static_cast<int>(d);
        } else if (distance < second_px) {
          second_px = distance;
        }
      }
      if (nearest >= 0 && nearest_px <= options.association_px &&
          second_px > options.ambiguity_px) {
        observations.push_back({c, neutral[m], pixels[c][nearest]});
      }
    }
  }
  const RigidPoseRefinement refined =
      RefineRigidPose(rig, observations, frame->rig_from_face, options.refinement);
  if (!refined.ok) return 0;
  const double rotation_change_deg = Eigen::AngleAxisd(refined.rig_from_object.rotation *
                                                       frame->rig_from_face.rotation.transpose())
                                         .angle() *
                                     180 / std::numbers::pi;
  const double translation_change_mm =
      (refined.rig_from_object.translation - frame->rig_from_face.translation).norm();
  if (rotation_change_deg > options.max_rotation_change_deg ||
      translation_change_mm > options.max_translation_change_mm)
    return 0;
  tracker.Repose(refined.rig_from_object, frame);
  return static_cast<int>(observations.size());
}

}  // namespace facecap
