#include "facecap/geometry/rigid3.h"

#include "facecap/geometry/rotation.h"

namespace facecap {

Rigid3 Rigid3::FromRotationVector(const Eigen::Vector3d& rotation_vector,
                                  const Eigen::Vector3d& translation) {
  return Rigid3(RotationVectorToQuaternion(rotation_vector), translation);
}

Eigen::Vector3d Rigid3::RotationVector() const { return MatrixToRotationVector(rotation); }

Eigen::Matrix<double, 3, 4> Rigid3::ToMatrix() const {
  Eigen::Matrix<double, 3, 4> matrix;
  matrix.leftCols<3>() = RotationMatrix();
  matrix.col(3) = translation;
  return matrix;
}

Rigid3 Rigid3::Inverse() const {
  const Eigen::Matrix3d inverse_rotation = rotation.transpose();
  return Rigid3(inverse_rotation, -(inverse_rotation * translation));
}

}  // namespace facecap
