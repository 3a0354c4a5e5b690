#pragma once

// A pinhole camera with OpenCV's distortion model (k1 k2 p1 p2 k3) and its pose in the rig.
// Camera axes follow OpenCV: x right, y down, z forward; pixel centres at integer coordinates.
//
// Normalised coordinates: x_n = X / Z, y_n = Y / Z of a point in the camera frame. Distortion
// maps undistorted normalised coordinates to distorted ones (OpenCV's documentation,
// "Camera Calibration and 3D Reconstruction"):
//   r^2 = x^2 + y^2,  s = 1 + k1 r^2 + k2 r^4 + k3 r^6
//   x_d = x s + 2 p1 x y + p2 (r^2 + 2 x^2),  y_d = y s + p1 (r^2 + 2 y^2) + 2 p2 x y
// and pixels are u = fx x_d + cx, v = fy y_d + cy.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "facecap/geometry/rigid3.h"

namespace facecap {

struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  // OpenCV's order: k1 k2 p1 p2 k3.
  std::array<double, 5> ToArray() const { return {k1, k2, p1, p2, k3}; }
  static Distortion FromArray(const std::array<double, 5>& values) {
    return {values[0], values[1], values[2], values[3], values[4]};
  }
  bool IsZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

struct Camera {
  std::string name;
  int image_width = 0;
  int image_height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Distortion distortion;
  Rigid3 cam_from_rig;

  Eigen::Matrix3d K() const;
  // K [R | t]: projects rig points to undistorted pixels.
  Eigen::Matrix<double, 3, 4> ProjectionMatrix() const;

  // Undistorted normalised -> distorted normalised, and its 2x2 Jacobian when asked.
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalized,
                          Eigen::Matrix2d* jacobian = nullptr) const;
  // Distorted normalised -> undistorted normalised: Newton's method on Distort, to 1e-6 px and
  // far below wherever the model is invertible (strong barrel distortion at the image corners
  // included, where OpenCV's fixed-point undistortPoints stops short). `jacobian_at_result`,
  // when given, receives Distort's Jacobian at the result (the last Newton matrix, for free).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& distorted_normalized,
                            Eigen::Matrix2d* jacobian_at_result = nullptr) const;

  // Point in this camera's frame (z > 0) -> distorted pixel, and its 2x3 Jacobian with respect
  // to the point when asked (the pinhole's, then Distort's, scaled by the focal lengths).
  Eigen::Vector2d ProjectFromCam(const Eigen::Vector3d& point_in_cam,
                                 Eigen::Matrix<double, 2, 3>* jacobian = nullptr) const;
  // Point in the rig frame -> distorted pixel; nullopt when the point is not in front of the
  // camera.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_in_rig) const;

  // Distorted pixel -> undistorted normalised coordinates (x_n, y_n).
  Eigen::Vector2d PixelToNormalized(const Eigen::Vector2d& pixel) const;
  // Undistorted normalised -> undistorted pixel (no distortion applied).
  Eigen::Vector2d NormalizedToUndistortedPixel(const Eigen::Vector2d& normalized) const;
  // Distorted pixel -> unit viewing ray in the camera frame.
  Eigen::Vector3d PixelToRayInCam(const Eigen::Vector2d& pixel) const;
  // Distorted pixel -> unit viewing ray in the rig frame (from CenterInRig()).
  Eigen::Vector3d PixelToRayInRig(const Eigen::Vector2d& pixel) const;

  Eigen::Vector3d CenterInRig() const;
  Eigen::Vector3d OpticalAxisInRig() const;
  bool IsInImage(const Eigen::Vector2d& pixel) const;
};

// Inline: the inner loop of undistortion and of every triangulation's Gauss-Newton step.
inline Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& normalized,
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

}  // namespace facecap
