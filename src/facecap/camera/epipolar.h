#pragma once

// Epipolar segments for a working depth range (paper section 3.3, NOTES.md): the face lies
// between a near and a far depth, so a detection in camera i can only correspond to points of
// camera j on a *segment* of its epipolar line, the image of the part of i's viewing ray inside
// the range.
//
// Lens distortion bends the image of that segment in j's pixels, so segments are held in
// undistorted normalised coordinates of j, where the image of a 3-D line segment is straight,
// and distances are converted to pixels with j's local scale at the tested detection.

#include <Eigen/Core>

#include "facecap/camera/camera.h"
#include "facecap/camera/rig.h"

namespace facecap {

// The working range of depths, measured along camera 0's optical axis (its z), in mm.
struct DepthRange {
  double near_mm = 400;
  double far_mm = 1500;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

// Depth of rig points along a camera's optical axis: depth(X) = direction . X + offset.
struct DepthAxis {
  Eigen::Vector3d direction_in_rig = Eigen::Vector3d::UnitZ();
  double offset_mm = 0;

  static DepthAxis OfCamera(const Camera& camera);
  double DepthOf(const Eigen::Vector3d& point_in_rig) const {
    return direction_in_rig.dot(point_in_rig) + offset_mm;
  }
};

// The image in camera j of the part of a viewing ray inside the depth range, in j's
// undistorted normalised coordinates. `valid` is false when no part of the ray inside the range
// lies in front of camera j.
struct EpipolarSegment {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // Image of the near end.
  Eigen::Vector2d end = Eigen::Vector2d::Zero();    // Image of the far end.
  bool valid = false;

  // Euclidean distance from `normalized` to the segment, in normalised units (infinite when
  // the segment is not valid).
  double DistanceTo(const Eigen::Vector2d& normalized) const;
};

// The segment in `camera_j` of the ray origin + s * direction (s > 0, rig frame) for the depths
// of `range` along `depth_axis`. The ray is clipped to the half-space in front of camera j.
EpipolarSegment EpipolarSegmentOfRay(const Eigen::Vector3d& origin_in_rig,
                                     const Eigen::Vector3d& direction_in_rig,
                                     const Camera& camera_j, const DepthAxis& depth_axis,
                                     const DepthRange& range);

// The segment in camera j of the (distorted) pixel `pixel_i` of camera i, depths measured from
// camera 0 of the rig.
EpipolarSegment EpipolarSegmentOfPixel(const Rig& rig, int camera_i, const Eigen::Vector2d& pixel_i,
                                       int camera_j, const DepthRange& range);

// Pixels per unit of undistorted normalised coordinates near `normalized`: the focal length
// times the local isotropic scale of the distortion, sqrt(fx fy |det J_distort|). Converts a
// pixel tolerance to normalised units (and back) at one point of the image.
double PixelsPerNormalizedUnit(const Camera& camera, const Eigen::Vector2d& normalized);

// Distance in pixels from the detection `pixel_j` of camera j to `segment` (a segment in j).
double DistanceToSegmentPx(const EpipolarSegment& segment, const Camera& camera_j,
                           const Eigen::Vector2d& pixel_j);

}  // namespace facecap
