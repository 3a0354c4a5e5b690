#pragma once

// Every pixel's viewing ray, computed once per camera: the undistorted normalised coordinates of
// the pixel centre (Camera::PixelToNormalized, exact Newton undistortion) and their derivative
// with respect to the pixel, so that sub-pixel samples cost a 2x2 product instead of another
// undistortion (the linearisation error over half a pixel is below 1e-4 px).

#include <Eigen/Core>
#include <vector>

#include "facecap/camera/camera.h"

namespace facecap {

class PixelRays {
 public:
  explicit PixelRays(const Camera& camera);

  int width() const { return width_; }
  int height() const { return height_; }
  // Undistorted normalised coordinates of pixel centre (x, y) and d(normalised)/d(pixel).
  const Eigen::Vector2f& Normalized(int x, int y) const { return normalized_[y * width_ + x]; }
  const Eigen::Matrix2f& Jacobian(int x, int y) const { return jacobian_[y * width_ + x]; }

 private:
  int width_, height_;
  std::vector<Eigen::Vector2f> normalized_;
  std::vector<Eigen::Matrix2f> jacobian_;
};

}  // namespace facecap
