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
  const Eigen::Vector3d centre_in_cam = camera.cam_from_rig * centre_in_rig;
  const Eigen::Vector3d normal_in_cam = camera.cam_from_rig.rotation * normal;
  int seen = 0;
  for (int ring = 0; ring < kRings; ++ring) {
    // Ring radii at the middle of equal-area annuli: every sample stands for the same area.
    const double rho = radius_mm * std::sqrt((ring + 0.5) / kRings);
    for (int k = 0; k < kPerRing; ++k) {
      const double angle = 2 * std::numbers::pi * (k + 0.5 * (ring % 2)) / kPerRing;
      const Eigen::Vector3d point =
          centre_in_rig + rho * (std::cos(angle) * e1 + std::sin(angle) * e2);
      if (normal.dot((camera_centre - point).normalized()) <= 0) continue;  // Turned away.
      const Eigen::Vector3d point_in_cam = camera.cam_from_rig * point;
      if (point_in_cam.z() <= 0) continue;
      const Eigen::Vector2d pixel = camera.ProjectFromCam(point_in_cam);
      const int x = static_cast<int>(std::lround(pixel.x()));
      const int y = static_cast<int>(std::lround(pixel.y()));
      if (x < 0 || y < 0 || x >= camera.image_width || y >= camera.image_height) continue;
      // The rasterizer's own rule (rasterizer.h): the disc shows only on a surface fragment, where
      // the line of sight through the pixel meets the disc's plane at most kDiscSinkMm behind
      // that fragment. So a sample over a hole in the mesh, or under skin that bulges over the
      // flat disc (an eyelid's fold), is not seen, as it is not drawn.
      const float inverse_depth = rasterizer.InverseDepthAt(x, y);
      if (inverse_depth <= 0) continue;
      const Eigen::Vector3d ray = camera.PixelToRayInCam(Eigen::Vector2d(x, y));
      const Eigen::Vector3d fragment = ray * (1.0 / (inverse_depth * ray.z()));
      const double facing = fragment.dot(normal_in_cam);
      if (facing >= 0) continue;
      const double t = centre_in_cam.dot(normal_in_cam) / facing;
      if ((t - 1) * fragment.z() > Rasterizer::kDiscSinkMm) continue;
      ++seen;
    }
  }
  result.visible_fraction = static_cast<double>(seen) / (kRings * kPerRing);
  return result;
}

}  // namespace facecap
