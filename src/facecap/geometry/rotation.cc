#include "facecap/geometry/rotation.h"

#include <cmath>

namespace facecap {

Eigen::Quaterniond RotationVectorToQuaternion(const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  // Below this angle sin(angle/2)/angle is 1/2 to double precision (Taylor: 1/2 - angle^2/48).
  if (angle < 1e-8) {
    return Eigen::Quaterniond(1.0, 0.5 * rotation_vector.x(), 0.5 * rotation_vector.y(),
                              0.5 * rotation_vector.z())
        .normalized();
  }
  const double scale = std::sin(0.5 * angle) / angle;
  return Eigen::Quaterniond(std::cos(0.5 * angle), scale * rotation_vector.x(),
                            scale * rotation_vector.y(), scale * rotation_vector.z());
}

Eigen::Vector3d QuaternionToRotationVector(const Eigen::Quaterniond& rotation) {
  Eigen::Quaterniond q = rotation.normalized();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // The same rotation, with angle in [0, pi].
  const double sin_half = q.vec().norm();
  if (sin_half < 1e-12) return 2.0 * q.vec();
  // atan2 keeps precision both near zero and near pi, unlike acos(w).
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return q.vec() * (angle / sin_half);
}

Eigen::Matrix3d RotationVectorToMatrix(const Eigen::Vector3d& rotation_vector) {
  return RotationVectorToQuaternion(rotation_vector).toRotationMatrix();
}

Eigen::Vector3d MatrixToRotationVector(const Eigen::Matrix3d& rotation) {
  return QuaternionToRotationVector(Eigen::Quaterniond(rotation));
}

double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return QuaternionToRotationVector(a.conjugate() * b).norm();
}

bool IsRotationMatrix(const Eigen::Matrix3d& rotation, double tolerance) {
  if (!rotation.allFinite()) return false;
  const double orthonormality =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthonormality <= tolerance && std::abs(rotation.determinant() - 1.0) <= tolerance;
}

}  // namespace facecap
