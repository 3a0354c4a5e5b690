#include "facecap/camera/epipolar.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "facecap/util/error.h"

namespace facecap {
namespace {

// Points closer than this to a camera's image plane are treated as behind it; far below any
// marker distance, far above rounding.
constexpr double kMinDepthInCamMm = 1e-3;

// Intersects [low, high] with {s : slope * s + value0 >= bound} (or <= when `at_most`).
bool ClipLinear(double value0, double slope, double bound, bool at_most, double* low,
                double* high) {
  if (at_most) {
    value0 = -value0;
    slope = -slope;
    bound = -bound;
  }
  // slope * s + value0 >= bound.
  if (slope == 0) return value0 >= bound;
  const double s = (bound - value0) / slope;
  if (slope > 0) {
    *low = std::max(*low, s);
  } else {
    *high = std::min(*high, s);
  }
  return *low <= *high;
}

}  // namespace

void DepthRange::Check() const {
  if (!std::isfinite(near_mm) || !(near_mm > 0)) {
    throw BadInput("depth range: near_mm",
                   "must be a finite depth > 0 mm (got " + std::to_string(near_mm) + ")");
  }
  if (!std::isfinite(far_mm) || !(far_mm > near_mm)) {
    throw BadInput("depth range: far_mm",
                   "must be finite and beyond near_mm (got " + std::to_string(far_mm) + ")",
                   "give the working range of the face's distance from camera 0");
  }
}

DepthAxis DepthAxis::OfCamera(const Camera& camera) {
  // z_cam = R.row(2) X + t.z.
  return {camera.cam_from_rig.rotation.row(2).transpose(), camera.cam_from_rig.translation.z()};
}

double EpipolarSegment::DistanceTo(const Eigen::Vector2d& normalized) const {
  if (!valid) return std::numeric_limits<double>::infinity();
  const Eigen::Vector2d along = end - start;
  const double length2 = along.squaredNorm();
  const double t =
      length2 > 0 ? std::clamp((normalized - start).dot(along) / length2, 0.0, 1.0) : 0.0;
  return (normalized - (start + t * along)).norm();
}

EpipolarSegment EpipolarSegmentOfRay(const Eigen::Vector3d& origin_in_rig,
                                     const Eigen::Vector3d& direction_in_rig,
                                     const Camera& camera_j, const DepthAxis& depth_axis,
                                     const DepthRange& range) {
  // Everything is linear in the ray parameter s: the depth, and the point's z in camera j.
  const Eigen::Matrix3d& rotation_j = camera_j.cam_from_rig.rotation;
  const Eigen::Vector3d origin_in_j = camera_j.cam_from_rig * origin_in_rig;
  const Eigen::Vector3d direction_in_j = rotation_j * direction_in_rig;
  const double depth0 = depth_axis.DepthOf(origin_in_rig);
  const double depth_slope = depth_axis.direction_in_rig.dot(direction_in_rig);

  EpipolarSegment segment;
  double low = 0, high = std::numeric_limits<double>::infinity();
  if (!ClipLinear(depth0, depth_slope, range.near_mm, false, &low, &high) ||
      !ClipLinear(depth0, depth_slope, range.far_mm, true, &low, &high) ||
      !ClipLinear(origin_in_j.z(), direction_in_j.z(), kMinDepthInCamMm, false, &low, &high) ||
      !std::isfinite(high)) {
    return segment;
  }
  const Eigen::Vector3d near_in_j = origin_in_j + low * direction_in_j;
  const Eigen::Vector3d far_in_j = origin_in_j + high * direction_in_j;
  segment.start = near_in_j.head<2>() / near_in_j.z();
  segment.end = far_in_j.head<2>() / far_in_j.z();
  segment.valid = true;
  return segment;
}

EpipolarSegment EpipolarSegmentOfPixel(const Rig& rig, int camera_i, const Eigen::Vector2d& pixel_i,
                                       int camera_j, const DepthRange& range) {
  const Camera& camera = rig.cameras.at(camera_i);
  return EpipolarSegmentOfRay(camera.CenterInRig(), camera.PixelToRayInRig(pixel_i),
                              rig.cameras.at(camera_j), DepthAxis::OfCamera(rig.cameras.at(0)),
                              range);
}

double PixelsPerNormalizedUnit(const Camera& camera, const Eigen::Vector2d& normalized) {
  Eigen::Matrix2d jacobian;
  camera.Distort(normalized, &jacobian);
  return std::sqrt(camera.fx * camera.fy * std::abs(jacobian.determinant()));
}

double DistanceToSegmentPx(const EpipolarSegment& segment, const Camera& camera_j,
                           const Eigen::Vector2d& pixel_j) {
  const Eigen::Vector2d normalized = camera_j.PixelToNormalized(pixel_j);
  return segment.DistanceTo(normalized) * PixelsPerNormalizedUnit(camera_j, normalized);
}

}  // namespace facecap
