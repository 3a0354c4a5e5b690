#pragma once

// A rigid transform between two frames. Convention (DESIGN.md): `b_from_a` maps a point's
// coordinates in frame a to frame b,
//
//   x_b = R * x_a + t,
//
// so transforms compose right to left: c_from_a = c_from_b * b_from_a.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace facecap {

// The rotation is held as a matrix, not a quaternion, so that a rotation read from a file
// (rig.yaml) is written back bit for bit and applying it is a plain matrix product.
struct Rigid3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
      : rotation(rotation.normalized().toRotationMatrix()), translation(translation) {}
  Rigid3(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation)
      : rotation(rotation), translation(translation) {}

  static Rigid3 FromRotationVector(const Eigen::Vector3d& rotation_vector,
                                   const Eigen::Vector3d& translation);

  const Eigen::Matrix3d& RotationMatrix() const { return rotation; }
  Eigen::Quaterniond RotationQuaternion() const { return Eigen::Quaterniond(rotation); }
  Eigen::Vector3d RotationVector() const;
  // [R | t], for projection matrices P = K [R | t].
  Eigen::Matrix<double, 3, 4> ToMatrix() const;

  // a_from_b for this b_from_a.
  Rigid3 Inverse() const;

  Eigen::Vector3d operator*(const Eigen::Vector3d& x_a) const {
    return rotation * x_a + translation;
  }
  // (c_from_b * b_from_a) maps a to c.
  Rigid3 operator*(const Rigid3& b_from_a) const {
    return Rigid3(rotation * b_from_a.rotation, rotation * b_from_a.translation + translation);
  }
};

}  // namespace facecap
