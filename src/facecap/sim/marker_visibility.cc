#include "facecap/sim/marker_visibility.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace facecap {

namespace {
constexpr int kRings = 4;
constexpr int kPerRing = 12;
}  // namespace

DiscVisibility MeasureDiscVisibility(const Rasterizer& rasterizer,
                                     const Eigen::Vector3d& centre_in_rig,
                                     const Eigen::Vector3d& normal_in_rig, double radius_mm) {
  const Camera& camera = rasterizer.camera();
  DiscVisibility result;
  if (const std::optional<Eigen::Vector2d> centre = camera.Project(centre_in_rig)) {
    result.centre_px = *centre;
    result.centre_in_front = true;
  }
  // Two axes spanning the disc's plane.
  const Eigen::Vector3d normal = normal_in_rig.normalized();
  const Eigen::Vector3d helper =
      std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = normal.cross(helper).normalized();
  const Eigen::Vector3d e2 = normal.cross(e1);
  const Eigen::Vector3d camera_centre = camera.CenterInRig();
  result.view_angle_deg =
      std::acos(std::clamp(normal.dot((camera_centre - centre_in_rig).normalized()), -1.0, 1.0)) *
      180 / std::numbers::pi;
  int seen = 0;
  for (int ring = 0; ring < kRings; ++ring) {
    // Ring radii at the middle of equal-area annuli: every sample stands for the same area.
    const double rho = radius_mm * std::sqrt((ring + 0.5) / kRings);
    for (int k = 0; k < kPerRing; ++k) {
      const double angle = 2 * std::numbers::pi * (k + 0.5 * (ring % 2)) / kPerRing;
      const Eigen::Vector3d point =
          centre_in_rig + rho * (std::cos(angle) * e1 + std::sin(angle) * e2);
      const Eigen::Vector3d to_camera = camera_centre - point;
      const double facing = normal.dot(to_camera.normalized());
      if (facing <= 0) continue;  // The disc is turned away.
      const Eigen::Vector3d point_in_cam = camera.cam_from_rig * point;
      if (point_in_cam.z() <= 0) continue;
      const Eigen::Vector2d pixel = camera.ProjectFromCam(point_in_cam);
      const int x = static_cast<int>(std::lround(pixel.x()));
      const int y = static_cast<int>(std::lround(pixel.y()));
      if (x < 0 || y < 0 || x >= camera.image_width || y >= camera.image_height) continue;
      const float inverse_depth = rasterizer.InverseDepthAt(x, y);
      if (inverse_depth > 0) {
        // The surface drawn at this pixel must not lie in front of the point. The tolerance
        // covers the depth change across half a pixel on a slanted surface (pixel footprint
        // times the slope, capped) plus the flat disc's distance from the curved skin.
        const double footprint_mm = point_in_cam.z() / camera.fx;
        const double slope = std::min(std::sqrt(1 - facing * facing) / facing, 6.0);
        const double tolerance_mm = 1.5 + 1.5 * footprint_mm * slope;
        if (1.0 / inverse_depth < point_in_cam.z() - tolerance_mm) continue;
      }
      ++seen;
    }
  }
  result.visible_fraction = static_cast<double>(seen) / (kRings * kPerRing);
  return result;
}

}  // namespace facecap
