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

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& distorted_normalized,
                                  Eigen::Matrix2d* jacobian_at_result) const {
  if (distortion.IsZero()) {
    if (jacobian_at_result != nullptr) jacobian_at_result->setIdentity();
    return distorted_normalized;
  }
  // Newton's method with step halving so that a step never makes the residual worse (it can
  // overshoot where the model bends strongly). The tolerance is a tenth of a micro-pixel at
  // f = 1000 px (1e-10 normalised), and a micro-pixel up to f = 10000 px. A step shorter than it
  // is taken without evaluating the model again: Newton's convergence is quadratic, so the point
  // it reaches is off by the square of that, and the Jacobian returned (at the point before) by
  // a relative 1e-10. The 2x2 Newton system is solved by its explicit inverse: every detection of
  // every frame is undistorted, and a pivoted LU costs several times more for the same answer.
  constexpr int kMaxIterations = 100;
  constexpr double kTolerance2 = 1e-10 * 1e-10;
  // Start from the radial factor's first-order inverse, taken at the distorted radius: its error
  // is second order in the distortion, where the distorted point's is first order, which saves
  // one of the three or four Newton steps.
  const double r2 = distorted_normalized.squaredNorm();
  const double radial = 1.0 + r2 * (distortion.k1 + r2 * (distortion.k2 + r2 * distortion.k3));
  Eigen::Vector2d estimate =
      radial > 0 ? Eigen::Vector2d(distorted_normalized / radial) : distorted_normalized;
  Eigen::Matrix2d jacobian;
  Eigen::Vector2d residual = Distort(estimate, &jacobian) - distorted_normalized;
  double residual2 = residual.squaredNorm();
  for (int iteration = 0; iteration < kMaxIterations && residual2 > kTolerance2; ++iteration) {
    const double determinant = jacobian(0, 0) * jacobian(1, 1) - jacobian(0, 1) * jacobian(1, 0);
    if (!(std::abs(determinant) > 0)) break;  // Singular: the model folds over here.
    const Eigen::Vector2d step =
        Eigen::Vector2d(jacobian(1, 1) * residual.x() - jacobian(0, 1) * residual.y(),
                        jacobian(0, 0) * residual.y() - jacobian(1, 0) * residual.x()) /
        determinant;
    if (step.squaredNorm() <= kTolerance2) {
      estimate -= step;
      break;
    }
    double scale = 1.0;
    for (int halving = 0; halving < 30; ++halving, scale *= 0.5) {
      const Eigen::Vector2d candidate = estimate - scale * step;
      Eigen::Matrix2d candidate_jacobian;
      const Eigen::Vector2d candidate_residual =
          Distort(candidate, &candidate_jacobian) - distorted_normalized;
      const double candidate_residual2 = candidate_residual.squaredNorm();
      if (candidate_residual2 < residual2) {
        estimate = candidate;
        residual = candidate_residual;
        residual2 = candidate_residual2;
        jacobian = candidate_jacobian;
        break;
      }
    }
    if (scale < 1e-8) break;  // No step improves: as close as the model allows.
  }
  if (jacobian_at_result != nullptr) *jacobian_at_result = jacobian;
  return estimate;
}

Eigen::Vector2d Camera::ProjectFromCam(const Eigen::Vector3d& point_in_cam,
                                       Eigen::Matrix<double, 2, 3>* jacobian) const {
  const Eigen::Vector2d normalized = point_in_cam.head<2>() / point_in_cam.z();
  Eigen::Matrix2d distort_jacobian;
  const Eigen::Vector2d distorted =
      Distort(normalized, jacobian != nullptr ? &distort_jacobian : nullptr);
  if (jacobian != nullptr) {
    const double inverse_depth = 1 / point_in_cam.z();
    Eigen::Matrix<double, 2, 3> pinhole;
    pinhole << inverse_depth, 0, -normalized.x() * inverse_depth,  //
        0, inverse_depth, -normalized.y() * inverse_depth;
    *jacobian = Eigen::Vector2d(fx, fy).asDiagonal() * distort_jacobian * pinhole;
  }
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
