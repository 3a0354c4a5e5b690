#include "facecap/sim/pixel_rays.h"

#include <Eigen/LU>

namespace facecap {

PixelRays::PixelRays(const Camera& camera)
    : width_(camera.image_width), height_(camera.image_height) {
  normalized_.resize(static_cast<size_t>(width_) * height_);
  jacobian_.resize(normalized_.size());
  const Eigen::Matrix2d pixel_from_distorted = Eigen::Vector2d(camera.fx, camera.fy).asDiagonal();
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const Eigen::Vector2d normalized = camera.PixelToNormalized(Eigen::Vector2d(x, y));
      Eigen::Matrix2d distort_jacobian;
      camera.Distort(normalized, &distort_jacobian);
      // pixel = K_2x2 * Distort(normalized): invert the chain.
      const Eigen::Matrix2d jacobian = (pixel_from_distorted * distort_jacobian).inverse();
      normalized_[y * width_ + x] = normalized.cast<float>();
      jacobian_[y * width_ + x] = jacobian.cast<float>();
    }
  }
}

}  // namespace facecap
