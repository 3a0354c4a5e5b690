#include "facecap/camera/triangulation.h"

#include <algorithm>
#include <array>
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

// Solves the symmetric positive semi-definite 3x3 system a x = b by LDL^T without pivoting,
// written out: both normal-equation solves of every triangulation go through here, and
// Eigen's pivoted LDLT costs several times more on a 3x3. nullopt when a pivot falls below
// kMinPivotRatio times the largest diagonal entry (rank < 3: parallel rays, one view).
std::optional<Eigen::Vector3d> SolveSymmetric3(const Eigen::Matrix3d& a, const Eigen::Vector3d& b) {
  const double threshold = kMinPivotRatio * a.diagonal().maxCoeff();
  const double d0 = a(0, 0);
  if (!(d0 > threshold)) return std::nullopt;
  const double l10 = a(1, 0) / d0;
  const double l20 = a(2, 0) / d0;
  const double d1 = a(1, 1) - l10 * a(1, 0);
  if (!(d1 > threshold)) return std::nullopt;
  const double l21 = (a(2, 1) - l20 * a(1, 0)) / d1;
  const double d2 = a(2, 2) - l20 * a(2, 0) - l21 * l21 * d1;
  if (!(d2 > threshold)) return std::nullopt;
  // Forward (L y = b), diagonal, backward (L^T x = z).
  const double y0 = b.x();
  const double y1 = b.y() - l10 * y0;
  const double y2 = b.z() - l20 * y0 - l21 * y1;
  const double x2 = y2 / d2;
  const double x1 = y1 / d1 - l21 * x2;
  const double x0 = y0 / d0 - l10 * x1 - l20 * x2;
  return Eigen::Vector3d(x0, x1, x2);
}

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
  return SolveSymmetric3(normal_matrix, normal_rhs);
}

std::optional<Eigen::Vector3d> RefineByGaussNewton(std::span<const TriangulationView> views,
                                                   std::uint64_t views_used,
                                                   const Eigen::Vector3d& initial_in_rig,
                                                   const TriangulationOptions& options,
                                                   double* reprojection_rms_px) {
  int view_count = 0;
  for (size_t k = 0; k < views.size(); ++k) view_count += IsUsed(views_used, k);
  if (view_count == 0) return std::nullopt;
  // The Jacobians of the last linearisation, by view, and its normal equations.
  std::array<Eigen::Matrix<double, 2, 3>, kMaxTriangulationViews> jacobians;
  Eigen::Matrix3d hessian = Eigen::Matrix3d::Zero();
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  // The cost at `at` and, with `linearise`, the Jacobians and normal equations there; nullopt
  // when the point is behind a camera.
  const auto evaluate = [&](const Eigen::Vector3d& at, bool linearise) -> std::optional<double> {
    double sum = 0;
    if (linearise) hessian.setZero();
    gradient.setZero();  // Without linearising: the chord gradient, the last Jacobians' J^T r.
    for (size_t k = 0; k < views.size(); ++k) {
      if (!IsUsed(views_used, k)) continue;
      Eigen::Vector2d residual;
      if (!ResidualAndJacobian(views[k], at, &residual, linearise ? &jacobians[k] : nullptr)) {
        return std::nullopt;
      }
      sum += residual.squaredNorm();
      if (linearise) hessian.noalias() += jacobians[k].transpose() * jacobians[k];
      gradient.noalias() += jacobians[k].transpose() * residual;
    }
    return sum;
  };
  Eigen::Vector3d point = initial_in_rig;
  std::optional<double> cost = evaluate(point, true);
  if (!cost) return std::nullopt;
  // Each step solves the last linearisation's normal equations. After a step the cost is
  // evaluated without linearising, and the same linearisation's step from the new point (the
  // chord step, from the new residuals) is solved. It differs from the Gauss-Newton step there
  // by the change of the Jacobians over the step, which is about (step / depth) J, times the
  // residuals: |step| |r| / f in all. When both are under half the tolerance, the point is within
  // the tolerance of the optimum and the solve ends without the Jacobians at the new point: on
  // the paper's rig with 0.1 px noise the DLT start is at most 5e-3 mm off, and a typical solve
  // linearises once. A step that does not lower the cost means the optimum is reached (or the
  // model is too non-linear there): the better point is kept.
  double smallest_focal_px = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < views.size(); ++k) {
    if (!IsUsed(views_used, k)) continue;
    smallest_focal_px = std::min({smallest_focal_px, views[k].camera->fx, views[k].camera->fy});
  }
  const double half_tolerance = 0.5 * options.step_tolerance_mm;
  bool linearised_here = true;
  for (int steps = 0; steps < options.max_iterations; ++steps) {
    if (!linearised_here) {
      evaluate(point, true);
      linearised_here = true;
    }
    const std::optional<Eigen::Vector3d> step = SolveSymmetric3(hessian, -gradient);
    if (!step || !step->allFinite() || step->norm() < options.step_tolerance_mm) break;
    const Eigen::Vector3d candidate = point + *step;
    const std::optional<double> candidate_cost = evaluate(candidate, false);
    if (!candidate_cost || *candidate_cost > *cost) break;
    point = candidate;
    cost = candidate_cost;
    linearised_here = false;
    if (step->norm() * std::sqrt(*cost) / smallest_focal_px >= half_tolerance) continue;
    const std::optional<Eigen::Vector3d> chord = SolveSymmetric3(hessian, -gradient);
    if (chord && chord->allFinite() && chord->norm() < half_tolerance) break;
  }
  *reprojection_rms_px = std::sqrt(*cost / view_count);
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
