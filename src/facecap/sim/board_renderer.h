#pragma once

// Renders a planar board exactly through the full camera model: for every sample of every
// output pixel, undistort -> ray -> intersect the board plane -> sample the board texture.
// Straight board edges come out bent by the lens as they do in a real camera, and no mesh
// approximation enters the corner positions that calibration is checked against.

#include <opencv2/core.hpp>

#include "facecap/camera/camera.h"
#include "facecap/geometry/rigid3.h"
#include "facecap/sim/board.h"
#include "facecap/sim/pixel_rays.h"

namespace facecap {

struct BoardLighting {
  // Radiance (DN) of a white (albedo 1) surface facing the light fully; ambient share of it.
  double white_dn = 230;
  double ambient = 0.35;
  // Direction towards the light, rig frame (above and slightly left of the cameras).
  Eigen::Vector3d to_light_in_rig = Eigen::Vector3d(-0.3, -0.8, -1.0).normalized();
  // The wall behind the board: radiance in DN at the image top and bottom (a soft gradient).
  double background_top_dn = 70;
  double background_bottom_dn = 45;
  // Samples per pixel along each axis (anti-aliasing by supersampling).
  int samples_per_axis = 4;

  void Check() const;
};

// Radiance (CV_32FC1, DN) of `board` at pose rig_from_board seen by `camera`. `rays` must be
// PixelRays(camera).
cv::Mat RenderBoardRadiance(const Camera& camera, const PixelRays& rays, const Board& board,
                            const Rigid3& rig_from_board, const BoardLighting& lighting);

}  // namespace facecap
