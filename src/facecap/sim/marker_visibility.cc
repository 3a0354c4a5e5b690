#include "facecap/sim/marker_visibility.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace facecap {

DiscVisibility MeasureDiscVisibility(const Rasterizer& rasterizer, int disc_index,
                                     const Eigen::Vector3d& centre_in_rig,
                                     const Eigen::Vector3d& normal_in_rig, double radius_mm) {
  const Camera& camera = rasterizer.camera();
  DiscVisibility result;
  if (const std::optional<Eigen::Vector2d> centre = camera.Project(centre_in_rig)) {
    result.centre_px = *centre;
    result.centre_in_front = true;
  }
  const Eigen::Vector3d normal = normal_in_rig.normalized();
  const Eigen::Vector3d camera_centre = camera.CenterInRig();
  result.view_angle_deg =
      std::acos(std::clamp(normal.dot((camera_centre - centre_in_rig).normalized()), -1.0, 1.0)) *
      180 / std::numbers::pi;
  // The disc's image lies within the box of its rim's projection, its soft rim within half a
  // pixel more (two are taken). A disc reaching behind the camera is not seen.
  const Eigen::Vector3d e1 = normal.unitOrthogonal();
  const Eigen::Vector3d e2 = normal.cross(e1);
  constexpr int kRimPoints = 32;
  Eigen::AlignedBox2d box;
  for (int k = 0; k < kRimPoints; ++k) {
    const double angle = 2 * std::numbers::pi * k / kRimPoints;
    const Eigen::Vector3d rim_in_cam =
        camera.cam_from_rig *
        (centre_in_rig + radius_mm * (std::cos(angle) * e1 + std::sin(angle) * e2));
    if (rim_in_cam.z() <= 0) return result;
    box.extend(camera.ProjectFromCam(rim_in_cam));
  }
  const int x0 = static_cast<int>(std::floor(box.min().x())) - 2;
  const int y0 = static_cast<int>(std::floor(box.min().y())) - 2;
  const int x1 = static_cast<int>(std::ceil(box.max().x())) + 2;
  const int y1 = static_cast<int>(std::ceil(box.max().y())) + 2;
  // The share of the disc's area seen: what the image shows of it over what it would show with
  // nothing hiding any of it, the image's frame included. Summed from the rasteriser's own
  // shares, so that the truth says exactly what the image holds: a disc whose rim the skin hides
  // (a lip's edge, a fold) or another disc covers is partly seen.
  double drawn = 0, whole = 0;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      whole += rasterizer.UnoccludedDiscShareAt(x, y, disc_index);
      if (x >= 0 && y >= 0 && x < camera.image_width && y < camera.image_height)
        drawn += rasterizer.DrawnDiscShareAt(x, y, disc_index);
    }
  }
  result.visible_fraction = whole > 0 ? std::min(1.0, drawn / whole) : 0.0;
  return result;
}

}  // namespace facecap
