#pragma once

// The pose of a rigid object (the head's rigid markers) refined against its image observations
// in every camera of the rig: robust Gauss-Newton on the reprojection error, as PoseLib's
// generalised absolute pose refinement. Beside a 3-D fit to triangulated points it weighs each
// image by its own noise and uses the markers only one camera sees (the temples of a turned
// head), which a triangulated fit must leave out.

#include <Eigen/Core>
#include <span>

#include "facecap/camera/rig.h"
#include "facecap/geometry/rigid3.h"

namespace facecap {

struct RigidPoseObservation {
  int camera = 0;
  Eigen::Vector3d point_in_object = Eigen::Vector3d::Zero();
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // Distorted image coordinates.
};

struct RigidPoseRefinementOptions {
  int max_iterations = 10;
  // Stop when the update (rad, and mm / 1000) is smaller. The reweighting converges linearly:
  // 1e-9 took a quarter of the standard take's frames to max_iterations for pose changes of
  // 1e-6 deg, a ten-thousandth of the pose's error there.
  double step_tolerance = 1e-6;
  // Cauchy weights of the reprojection residuals, w = 1 / (1 + (r / s)^2), with
  // s = max(noise_px, 1.4826 x the median residual).
  double noise_px = 0.15;
};

struct RigidPoseRefinement {
  bool ok = false;
  Rigid3 rig_from_object;
  double rms_px = 0;  // Unweighted RMS reprojection error at the result.
  int iterations = 0;
};

// Needs at least three observations and a start in front of the cameras; otherwise ok is false
// and the start is returned.
RigidPoseRefinement RefineRigidPose(const Rig& rig,
                                    std::span<const RigidPoseObservation> observations,
                                    const Rigid3& rig_from_object,
                                    const RigidPoseRefinementOptions& options = {});

}  // namespace facecap
