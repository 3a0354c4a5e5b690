#include "facecap/camera/rigid_pose_refinement.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <vector>

#include "facecap/geometry/cauchy_weights.h"

namespace facecap {
namespace {

// Residuals (projection minus observation) of every observation under a pose; nullopt when a
// point falls behind its camera.
std::optional<Eigen::VectorXd> Residuals(const Rig& rig,
                                         std::span<const RigidPoseObservation> observations,
                                         const Rigid3& rig_from_object) {
  Eigen::VectorXd residuals(2 * observations.size());
  for (size_t n = 0; n < observations.size(); ++n) {
    const RigidPoseObservation& o = observations[n];
    const Camera& camera = rig.cameras[o.camera];
    const Eigen::Vector3d in_cam = camera.cam_from_rig * (rig_from_object * o.point_in_object);
    if (in_cam.z() <= 0) return std::nullopt;
    residuals.segment<2>(2 * n) = camera.ProjectFromCam(in_cam) - o.pixel;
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
  std::optional<Eigen::VectorXd> residuals = Residuals(rig, observations, rig_from_object);
  if (!residuals) return result;

  Eigen::MatrixXd jacobian(2 * count, 6);
  std::vector<double> norms(count), weights(count);
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    for (int n = 0; n < count; ++n) norms[n] = residuals->segment<2>(2 * n).norm();
    CauchyWeights(norms, options.noise_px, 1.0, weights);
    // The Jacobian by central differences of each residual in the six step directions: the
    // projection with OpenCV's distortion has no short closed-form derivative.
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
      const double h = k < 3 ? 1e-6 : 1e-3;
      step(k) = h;
      const std::optional<Eigen::VectorXd> plus =
          Residuals(rig, observations, Moved(result.rig_from_object, step));
      step(k) = -h;
      const std::optional<Eigen::VectorXd> minus =
          Residuals(rig, observations, Moved(result.rig_from_object, step));
      if (!plus || !minus) return result;
      jacobian.col(k) = (*plus - *minus) / (2 * h);
    }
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
    const std::optional<Eigen::VectorXd> moved_residuals = Residuals(rig, observations, moved);
    if (!moved_residuals) return result;
    result.rig_from_object = moved;
    residuals = moved_residuals;
    result.iterations = iteration + 1;
    if (step.head<3>().norm() + 1e-3 * step.tail<3>().norm() < options.step_tolerance) break;
  }
  result.ok = true;
  result.rms_px = std::sqrt(residuals->squaredNorm() / count);
  return result;
}

}  // namespace facecap
