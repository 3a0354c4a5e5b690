#pragma once

// Conversions between the rotation representations facecap uses: rotation vectors (axis times
// angle in radians, as in OpenCV's Rodrigues and truth/head_pose.csv), unit quaternions and
// 3x3 matrices. All are exact to rounding, including at zero angle and near pi.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace facecap {

Eigen::Matrix3d RotationVectorToMatrix(const Eigen::Vector3d& rotation_vector);
// The rotation vector of angle in [0, pi]; `rotation` must be orthonormal with det +1.
Eigen::Vector3d MatrixToRotationVector(const Eigen::Matrix3d& rotation);
Eigen::Quaterniond RotationVectorToQuaternion(const Eigen::Vector3d& rotation_vector);
Eigen::Vector3d QuaternionToRotationVector(const Eigen::Quaterniond& rotation);

// Angle in radians of the rotation that takes `a` to `b`.
double RotationAngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

// True when `rotation` is orthonormal and has det +1, each to `tolerance`.
bool IsRotationMatrix(const Eigen::Matrix3d& rotation, double tolerance = 1e-6);

}  // namespace facecap
