#pragma once

// How much of a marker disc a camera sees (truth/visibility.csv): the share of the disc's image
// that the rasteriser drew, inside the image and not hidden by anything in front of it, by skin
// over its rim or by another disc.

#include <Eigen/Core>

#include "facecap/sim/rasterizer.h"

namespace facecap {

// The truth's `visible` flag: at least half of the disc seen, at most this far from face on.
// Beyond 70 deg a disc's image is under a third as wide as it is long (1.5-3 px for 3-6 mm
// markers at 800 mm) and its retro-reflective return fades (rasterizer.h): no marker detector
// resolves it as a disc, and a real capture's markers are placed so that two cameras see each
// one closer to face on. visibility.csv keeps the share seen and the angle for other choices.
constexpr double kMaxVisibleViewAngleDeg = 70;
constexpr double kMinVisibleFraction = 0.5;

constexpr bool IsVisible(double visible_fraction, double view_angle_deg) {
  return visible_fraction >= kMinVisibleFraction && view_angle_deg <= kMaxVisibleViewAngleDeg;
}

struct DiscVisibility {
  double visible_fraction = 0;  // 0..1, share of the disc's area seen.
  Eigen::Vector2d centre_px = Eigen::Vector2d::Constant(std::nan(""));  // With distortion.
  bool centre_in_front = false;
  // Angle between the disc's normal and the line of sight from its centre to the camera: 0 face
  // on, 90 edge on; the disc's image is cos(angle) as wide as it is long.
  double view_angle_deg = 90;
};

// `rasterizer` must have drawn the scene the disc lies in (its last pass, unjittered) for its
// camera, with the disc as disc_index of the pass's discs.
DiscVisibility MeasureDiscVisibility(const Rasterizer& rasterizer, int disc_index,
                                     const Eigen::Vector3d& centre_in_rig,
                                     const Eigen::Vector3d& normal_in_rig, double radius_mm);

}  // namespace facecap
