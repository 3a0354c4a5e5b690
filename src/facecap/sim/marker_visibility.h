#pragma once

// How much of a marker disc a camera sees (truth/visibility.csv): the share of the disc's area
// that is in front of the camera, inside the image, on the side of the surface facing the
// camera and not behind anything else in the depth buffer.

#include <Eigen/Core>

#include "facecap/sim/rasterizer.h"

namespace facecap {

struct DiscVisibility {
  double visible_fraction = 0;  // 0..1, share of the disc's area seen.
  Eigen::Vector2d centre_px = Eigen::Vector2d::Constant(std::nan(""));  // With distortion.
  bool centre_in_front = false;
};

// `rasterizer` must hold the depth of the scene the disc lies in (its last pass, unjittered) for
// its camera. The disc is sampled at 48 points of equal area.
DiscVisibility MeasureDiscVisibility(const Rasterizer& rasterizer,
                                     const Eigen::Vector3d& centre_in_rig,
                                     const Eigen::Vector3d& normal_in_rig, double radius_mm);

}  // namespace facecap
