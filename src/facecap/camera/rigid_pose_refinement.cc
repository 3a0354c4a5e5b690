#include "facecap/camera/rigid_pose_refinement.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <vector>

#include "facecap/geometry/cauchy_weights.h"

namespace facecap {
namespace {

// Residuals (projection minus observation) of every observation under a pose and, when
// `jacobian` is given, their derivatives in the six step directions of Moved (rotation vector,
// translation); nullopt when a point falls behind its camera. The Jacobian by the chain rule:
// the step moves the point in the rig by d(turn q)/dw = -[q]x with q its rotated offset from
// the object's origin, and by the translation itself; the camera turns that and projects it
// (Camera::ProjectFromCam's Jacobian).
std::optional<Eigen::VectorXd> Residuals(const Rig& rig,
                                         std::span<const RigidPoseObservation> observations,
                                         const Rigid3& rig_from_object,
                                         Eigen::MatrixXd* jacobian = nullptr) {
  Eigen::VectorXd residuals(2 * observations.size());
  if (jacobian != nullptr) jacobian->resize(2 * observations.size(), 6);
  for (size_t n = 0; n < observations.size(); ++n) {
    const RigidPoseObservation& o = observations[n];
    const Camera& camera = rig.cameras[o.camera];
    const Eigen::Vector3d turned = rig_from_object.rotation * o.point_in_object;
    const Eigen::Vector3d in_cam = camera.cam_from_rig * (turned + rig_from_object.translation);
    if (in_cam.z() <= 0) return std::nullopt;
    Eigen::Matrix<double, 2, 3> pixel_from_cam;
    residuals.segment<2>(2 * n) =
        camera.ProjectFromCam(in_cam, jacobian != nullptr ? &pixel_from_cam : nullptr) - o.pixel;
    if (jacobian == nullptr) continue;
    const Eigen::Matrix<double, 2, 3> pixel_from_rig =
        pixel_from_cam * camera.cam_from_rig.rotation;
    Eigen::Matrix3d minus_cross;
    minus_cross << 0, turned.z(), -turned.y(),  //
        -turned.z(), 0, turned.x(),             //
        turned.y(), -turned.x(), 0;
    jacobian->block<2, 3>(2 * n, 0) = pixel_from_rig * minus_cross;
    jacobian->block<2, 3>(2 * n, 3) = pixel_from_rig;
  }
  return residuals;
}

// The pose moved by a rotation vector (rig axes, about the object's origin, so that rotation and
// translation stay apart) and a translation (mm).
Rigid3 Moved(const Rigid3& pose, const Eigen::Matrix<double, 6, 1>& step) {
  Rigid3 moved;
  const double angle = step.head<3>().norm();
  const Eigen::Matrix3d turn =
      angle > 0 ? Eigen::AngleAxisd(angle, step.head<3>() / angle).toRotationMatrix()
                : Eigen::Matrix3d::Identity();
  moved.rotation = turn * pose.rotation;
  moved.translation = pose.translation + step.tail<3>();
  return moved;
}

}  // namespace

RigidPoseRefinement RefineRigidPose(const Rig& rig,
                                    std::span<const RigidPoseObservation> observations,
                                    const Rigid3& rig_from_object,
                                    const RigidPoseRefinementOptions& options) {
  RigidPoseRefinement result;
  result.rig_from_object = rig_from_object;
  const int count = static_cast<int>(observations.size());
  if (count < 3) return result;
  Eigen::MatrixXd jacobian;
  std::optional<Eigen::VectorXd> residuals =
      Residuals(rig, observations, rig_from_object, &jacobian);
  if (!residuals) return result;

  Eigen::MatrixXd moved_jacobian;  // Swapped with `jacobian` when a step is taken.
  std::vector<double> norms(count), weights(count);
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    for (int n = 0; n < count; ++n) norms[n] = residuals->segment<2>(2 * n).norm();
    CauchyWeights(norms, options.noise_px, 1.0, weights);
    Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
    for (int n = 0; n < count; ++n) {
      const auto rows = jacobian.middleRows<2>(2 * n);
      normal += weights[n] * rows.transpose() * rows;
      gradient += weights[n] * rows.transpose() * residuals->segment<2>(2 * n);
    }
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solver(normal);
    if (solver.info() != Eigen::Success || !solver.isPositive()) return result;
    const Eigen::Matrix<double, 6, 1> step = -solver.solve(gradient);
    if (!step.allFinite()) return result;
    const Rigid3 moved = Moved(result.rig_from_object, step);
    const std::optional<Eigen::VectorXd> moved_residuals =
        Residuals(rig, observations, moved, &moved_jacobian);
    if (!moved_residuals) return result;
    result.rig_from_object = moved;
    residuals = moved_residuals;
    jacobian.swap(moved_jacobian);
    result.iterations = iteration + 1;
    if (step.head<3>().norm() + 1e-3 * step.tail<3>().norm() < options.step_tolerance) break;
  }
  result.ok = true;
  result.rms_px = std::sqrt(residuals->squaredNorm() / count);
  return result;
}

}  // namespace facecap
