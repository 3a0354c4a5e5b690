#include "facecap/camera/camera.h"

#include <cmath>

namespace facecap {

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Eigen::Matrix<double, 3, 4> Camera::ProjectionMatrix() const {
  return K() * cam_from_rig.ToMatrix();
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& normalized,
                                Eigen::Matrix2d* jacobian) const {
  const auto& [k1, k2, p1, p2, k3] = distortion;
  const double x = normalized.x();
  const double y = normalized.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const Eigen::Vector2d distorted(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                                  y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
  if (jacobian != nullptr) {
    // d radial / d r2, then the chain rule through r2 = x^2 + y^2.
    const double radial_d_r2 = k1 + r2 * (2 * k2 + 3 * k3 * r2);
    (*jacobian)(0, 0) = radial + 2 * x * x * radial_d_r2 + 2 * p1 * y + 6 * p2 * x;
    (*jacobian)(0, 1) = 2 * x * y * radial_d_r2 + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 0) = 2 * x * y * radial_d_r2 + 2 * p1 * x + 2 * p2 * y;
    (*jacobian)(1, 1) = radial + 2 * y * y * radial_d_r2 + 6 * p1 * y + 2 * p2 * x;
  }
  return distorted;
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& distorted_normalized) const {
  if (distortion.IsZero()) return distorted_normalized;
  // Newton's method from the distorted point, with step halving so that a step never makes
  // the residual worse (it can overshoot where the model bends strongly). The tolerance is far
  // below a micro-pixel for any focal length facecap meets.
  constexpr int kMaxIterations = 100;
  constexpr double kTolerance = 1e-14;
  Eigen::Vector2d estimate = distorted_normalized;
  Eigen::Matrix2d jacobian;
  Eigen::Vector2d residual = Distort(estimate, &jacobian) - distorted_normalized;
  for (int iteration = 0; iteration < kMaxIterations && residual.norm() > kTolerance; ++iteration) {
    const Eigen::Vector2d step = jacobian.partialPivLu().solve(residual);
    double scale = 1.0;
    for (int halving = 0; halving < 30; ++halving, scale *= 0.5) {
      const Eigen::Vector2d candidate = estimate - scale * step;
      Eigen::Matrix2d candidate_jacobian;
      const Eigen::Vector2d candidate_residual =
          Distort(candidate, &candidate_jacobian) - distorted_normalized;
      if (candidate_residual.norm() < residual.norm()) {
        estimate = candidate;
        residual = candidate_residual;
        jacobian = candidate_jacobian;
        break;
      }
    }
    if (scale < 1e-8) break;  // No step improves: as close as the model allows.
  }
  return estimate;
}

Eigen::Vector2d Camera::ProjectFromCam(const Eigen::Vector3d& point_in_cam) const {
  const Eigen::Vector2d distorted = Distort(point_in_cam.head<2>() / point_in_cam.z());
  return Eigen::Vector2d(fx * distorted.x() + cx, fy * distorted.y() + cy);
}

std::optional<Eigen::Vector2d> Camera::Project(const Eigen::Vector3d& point_in_rig) const {
  const Eigen::Vector3d point_in_cam = cam_from_rig * point_in_rig;
  if (point_in_cam.z() <= 0) return std::nullopt;
  return ProjectFromCam(point_in_cam);
}

Eigen::Vector2d Camera::PixelToNormalized(const Eigen::Vector2d& pixel) const {
  return Undistort(Eigen::Vector2d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy));
}

Eigen::Vector2d Camera::NormalizedToUndistortedPixel(const Eigen::Vector2d& normalized) const {
  return Eigen::Vector2d(fx * normalized.x() + cx, fy * normalized.y() + cy);
}

Eigen::Vector3d Camera::PixelToRayInCam(const Eigen::Vector2d& pixel) const {
  return PixelToNormalized(pixel).homogeneous().normalized();
}

Eigen::Vector3d Camera::PixelToRayInRig(const Eigen::Vector2d& pixel) const {
  return cam_from_rig.rotation.transpose() * PixelToRayInCam(pixel);
}

Eigen::Vector3d Camera::CenterInRig() const { return cam_from_rig.Inverse().translation; }

Eigen::Vector3d Camera::OpticalAxisInRig() const {
  return cam_from_rig.rotation.transpose() * Eigen::Vector3d::UnitZ();
}

bool Camera::IsInImage(const Eigen::Vector2d& pixel) const {
  // Pixel centres are integers, so the image spans [-0.5, size - 0.5].
  return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() <= image_width - 0.5 &&
         pixel.y() <= image_height - 0.5;
}

}  // namespace facecap
