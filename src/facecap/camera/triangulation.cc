#include "facecap/camera/triangulation.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "facecap/util/error.h"

namespace facecap {
namespace {

// Points closer than this to a camera's image plane count as behind it.
constexpr double kMinDepthInCamMm = 1e-3;
// Below this ratio of the smallest to the largest pivot, the normal equations are singular:
// the rays are parallel (or there is only one).
constexpr double kMinPivotRatio = 1e-12;

bool IsUsed(std::uint64_t views_used, size_t k) { return (views_used >> k) & 1; }

// Residual Project(X) - pixel of one view and, when asked, its 2x3 Jacobian with respect to X:
// diag(fx, fy) * J_distort * d(normalised)/d(X_cam) * R. False when X is behind the camera.
bool ResidualAndJacobian(const TriangulationView& view, const Eigen::Vector3d& point_in_rig,
                         Eigen::Vector2d* residual, Eigen::Matrix<double, 2, 3>* jacobian) {
  const Camera& camera = *view.camera;
  const Eigen::Vector3d point_in_cam = camera.cam_from_rig * point_in_rig;
  if (point_in_cam.z() < kMinDepthInCamMm) return false;
  const double inverse_z = 1.0 / point_in_cam.z();
  const Eigen::Vector2d normalized = point_in_cam.head<2>() * inverse_z;
  Eigen::Matrix2d distort_jacobian;
  const Eigen::Vector2d distorted =
      camera.Distort(normalized, jacobian != nullptr ? &distort_jacobian : nullptr);
  *residual = Eigen::Vector2d(camera.fx * distorted.x() + camera.cx - view.pixel.x(),
                              camera.fy * distorted.y() + camera.cy - view.pixel.y());
  if (jacobian != nullptr) {
    Eigen::Matrix<double, 2, 3> normalized_from_cam;
    normalized_from_cam << inverse_z, 0, -normalized.x() * inverse_z, 0, inverse_z,
        -normalized.y() * inverse_z;
    Eigen::Matrix2d pixel_from_distorted = distort_jacobian;
    pixel_from_distorted.row(0) *= camera.fx;
    pixel_from_distorted.row(1) *= camera.fy;
    *jacobian = pixel_from_distorted * normalized_from_cam * camera.cam_from_rig.rotation;
  }
  return true;
}

}  // namespace

TriangulationView MakeTriangulationView(const Camera& camera, const Eigen::Vector2d& pixel) {
  return {&camera, pixel, camera.PixelToNormalized(pixel)};
}

void TriangulationOptions::Check() const {
  if (max_iterations < 0) throw BadInput("triangulation: max_iterations", "must be >= 0");
  if (!(step_tolerance_mm > 0)) {
    throw BadInput("triangulation: step_tolerance_mm", "must be > 0 mm");
  }
  if (!(max_reprojection_px > 0)) {
    throw BadInput("triangulation: max_reprojection_px", "must be > 0 px",
                   "a few times the detector's centroid noise is a good value");
  }
}

std::optional<Eigen::Vector3d> TriangulateLinear(std::span<const TriangulationView> views,
                                                 std::uint64_t views_used) {
  Eigen::Matrix3d normal_matrix = Eigen::Matrix3d::Zero();
  Eigen::Vector3d normal_rhs = Eigen::Vector3d::Zero();
  int view_count = 0;
  for (size_t k = 0; k < views.size(); ++k) {
    if (!IsUsed(views_used, k)) continue;
    const Rigid3& cam_from_rig = views[k].camera->cam_from_rig;
    const Eigen::Matrix3d& r = cam_from_rig.rotation;
    const Eigen::Vector3d& t = cam_from_rig.translation;
    for (int axis = 0; axis < 2; ++axis) {
      const double x = views[k].normalized[axis];
      const Eigen::Vector3d row = x * r.row(2).transpose() - r.row(axis).transpose();
      const double rhs = t[axis] - x * t.z();
      normal_matrix.noalias() += row * row.transpose();
      normal_rhs += rhs * row;
    }
    ++view_count;
  }
  if (view_count < 2) return std::nullopt;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(normal_matrix);
  const Eigen::Vector3d pivots = ldlt.vectorD().cwiseAbs();
  if (!(pivots.minCoeff() > kMinPivotRatio * pivots.maxCoeff())) return std::nullopt;
  return ldlt.solve(normal_rhs);
}

std::optional<Eigen::Vector3d> RefineByGaussNewton(std::span<const TriangulationView> views,
                                                   std::uint64_t views_used,
                                                   const Eigen::Vector3d& initial_in_rig,
                                                   const TriangulationOptions& options,
                                                   double* reprojection_rms_px) {
  int view_count = 0;
  for (size_t k = 0; k < views.size(); ++k) view_count += IsUsed(views_used, k);
  if (view_count == 0) return std::nullopt;
  Eigen::Vector3d point = initial_in_rig;
  Eigen::Vector3d previous_point = point;
  double previous_cost = std::numeric_limits<double>::infinity();
  double cost = previous_cost;
  bool converged = false;
  // Each pass evaluates the cost at `point` and, while steps remain, linearises there; the last
  // pass only evaluates. A step that does not lower the cost means the optimum is reached (or
  // the model is too non-linear there): the better point is kept.
  for (int iteration = 0;; ++iteration) {
    const bool linearise = iteration < options.max_iterations && !converged;
    Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
    cost = 0;
    bool in_front = true;
    for (size_t k = 0; k < views.size() && in_front; ++k) {
      if (!IsUsed(views_used, k)) continue;
      Eigen::Vector2d residual;
      Eigen::Matrix<double, 2, 3> jacobian;
      in_front = ResidualAndJacobian(views[k], point, &residual, linearise ? &jacobian : nullptr);
      cost += residual.squaredNorm();
      if (linearise) {
        hessian.noalias() += jacobian.transpose() * jacobian;
        gradient.noalias() += jacobian.transpose() * residual;
      }
    }
    if (!in_front && iteration == 0) return std::nullopt;
    if (!in_front || cost > previous_cost) {
      point = previous_point;
      cost = previous_cost;
      break;
    }
    if (!linearise) break;
    const Eigen::Vector3d step = -hessian.ldlt().solve(gradient);
    if (!step.allFinite()) break;
    previous_point = point;
    previous_cost = cost;
    point += step;
    converged = step.norm() < options.step_tolerance_mm;
  }
  *reprojection_rms_px = std::sqrt(cost / view_count);
  return point;
}

double ReprojectionRmsPx(std::span<const TriangulationView> views, std::uint64_t views_used,
                         const Eigen::Vector3d& point_in_rig) {
  double sum = 0;
  int view_count = 0;
  for (size_t k = 0; k < views.size(); ++k) {
    if (!IsUsed(views_used, k)) continue;
    Eigen::Vector2d residual;
    if (!ResidualAndJacobian(views[k], point_in_rig, &residual, nullptr)) {
      return std::numeric_limits<double>::infinity();
    }
    sum += residual.squaredNorm();
    ++view_count;
  }
  return view_count > 0 ? std::sqrt(sum / view_count) : 0.0;
}

TriangulatedPoint Triangulate(std::span<const TriangulationView> views,
                              const TriangulationOptions& options) {
  TriangulatedPoint result;
  if (views.size() < 2 || views.size() > static_cast<size_t>(kMaxTriangulationViews)) {
    return result;
  }
  const std::uint64_t all_views =
      views.size() == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << views.size()) - 1;
  const auto solve = [&](std::uint64_t views_used) {
    TriangulatedPoint point;
    point.views_used = views_used;
    const std::optional<Eigen::Vector3d> linear = TriangulateLinear(views, views_used);
    if (!linear) return point;
    const std::optional<Eigen::Vector3d> refined =
        RefineByGaussNewton(views, views_used, *linear, options, &point.reprojection_rms_px);
    if (!refined) {
      point.status = TriangulationStatus::kBehindCamera;
      return point;
    }
    point.point_in_rig = *refined;
    point.status = point.reprojection_rms_px <= options.max_reprojection_px
                       ? TriangulationStatus::kOk
                       : TriangulationStatus::kReprojectionTooLarge;
    return point;
  };
  result = solve(all_views);
  if (result.status != TriangulationStatus::kReprojectionTooLarge ||
      !options.retry_without_worst_view || views.size() < 3) {
    return result;
  }
  // One spurious blob in one view pulls the point off every view; its own residual is the
  // largest (section 3.3's single-view outliers). Leave it out once and solve again.
  int worst_view = -1;
  double worst_error = -1;
  for (size_t k = 0; k < views.size(); ++k) {
    Eigen::Vector2d residual;
    if (!ResidualAndJacobian(views[k], result.point_in_rig, &residual, nullptr)) continue;
    if (residual.squaredNorm() > worst_error) {
      worst_error = residual.squaredNorm();
      worst_view = static_cast<int>(k);
    }
  }
  if (worst_view < 0) return result;
  TriangulatedPoint retried = solve(all_views & ~(std::uint64_t{1} << worst_view));
  retried.dropped_view = worst_view;
  return retried;
}

}  // namespace facecap
