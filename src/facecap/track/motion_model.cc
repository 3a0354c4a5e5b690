#include "facecap/track/motion_model.h"

#include <array>

#include "facecap/geometry/rotation.h"

namespace facecap {

void MotionModelOptions::Check() const {
  if (!(cycle_time_s > 0.0) || !std::isfinite(cycle_time_s)) {
    throw BadInput("MotionModelOptions: field 'cycle_time_s'",
                   "must be > 0 (got " + std::to_string(cycle_time_s) + ")");
  }
}

Rigid3 PoseMotion::Predict(double horizon_s) const {
  const Eigen::Vector3d rotation_step =
      horizon_s * angular_velocity + (0.5 * horizon_s * horizon_s) * angular_acceleration;
  return Rigid3(
      RotationVectorToMatrix(rotation_step) * pose.rotation,
      pose.translation + horizon_s * velocity + (0.5 * horizon_s * horizon_s) * acceleration);
}

PoseMotion EstimatePoseMotion(std::span<const Rigid3> history, const MotionModelOptions& options) {
  options.Check();
  if (history.empty()) throw BadInput("motion model", "the pose history is empty");
  // The rotation as an accumulated angle along the increments: theta_k = 0 at the latest
  // frame, theta_{k-1} = -omega_k, theta_{k-2} = -omega_k - omega_{k-1}. Vector motion of those
  // gives the differences of the increments, exactly as Eq. 2 wants.
  const size_t k = history.size() - 1;
  const size_t used = std::min<size_t>(history.size(), 3);
  std::array<Eigen::Vector3d, 3> angles;
  std::array<Eigen::Vector3d, 3> translations;
  Eigen::Vector3d angle = Eigen::Vector3d::Zero();
  for (size_t back = 0; back < used; ++back) {
    const size_t frame = k - back;
    if (back > 0) {
      angle -=
          MatrixToRotationVector(history[frame + 1].rotation * history[frame].rotation.transpose());
    }
    angles[used - 1 - back] = angle;
    translations[used - 1 - back] = history[frame].translation;
  }
  const VectorMotion<Eigen::Vector3d> rotation = EstimateVectorMotion<Eigen::Vector3d>(
      std::span<const Eigen::Vector3d>(angles.data(), used), options);
  const VectorMotion<Eigen::Vector3d> translation = EstimateVectorMotion<Eigen::Vector3d>(
      std::span<const Eigen::Vector3d>(translations.data(), used), options);
  PoseMotion motion;
  motion.pose = history[k];
  motion.angular_velocity = rotation.velocity;
  motion.angular_acceleration = rotation.acceleration;
  motion.velocity = translation.velocity;
  motion.acceleration = translation.acceleration;
  motion.frames_used = static_cast<int>(used);
  return motion;
}

}  // namespace facecap
