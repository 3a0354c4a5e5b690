#include "facecap/geometry/horn_alignment.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace facecap {
namespace {

// Collinear (or coincident) sets leave the rotation about their line free: the two largest
// eigenvalues of N coincide. Without noise they are s1 + s2 + s3 and s1 - s2 - s3 for the
// principal moments s1 >= s2 >= s3, a gap of 2 (s2 + s3); a gap below this fraction of the
// moments' scale counts as none (points within ~1e-5 of the extent from a line).
constexpr double kMinRelativeEigenvalueGap = 1e-9;

// Horn's 4x4 symmetric matrix for the cross-covariance k = sum (p - m_p)(q - m_q)^T, whose
// largest eigenvector is the unit quaternion (w, x, y, z) of the optimal rotation (Horn 1987,
// Eq. 4.5 there).
Eigen::Matrix4d HornMatrix(const Eigen::Matrix3d& k) {
  const double sxx = k(0, 0), sxy = k(0, 1), sxz = k(0, 2);
  const double syx = k(1, 0), syy = k(1, 1), syz = k(1, 2);
  const double szx = k(2, 0), szy = k(2, 1), szz = k(2, 2);
  Eigen::Matrix4d n;
  n << sxx + syy + szz, syz - szy, szx - sxz, sxy - syx,  //
      syz - szy, sxx - syy - szz, sxy + syx, szx + sxz,   //
      szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy,  //
      sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz;
  return n;
}

HornAlignment Fail(AlignmentStatus status, std::string message) {
  HornAlignment result;
  result.status = status;
  result.message = std::move(message);
  return result;
}

}  // namespace

HornAlignment AlignHorn(std::span<const Eigen::Vector3d> points_p,
                        std::span<const Eigen::Vector3d> points_q,
                        std::span<const double> weights) {
  if (points_p.size() != points_q.size()) {
    return Fail(AlignmentStatus::kInvalidInput, "point sets differ in size (" +
                                                    std::to_string(points_p.size()) + " and " +
                                                    std::to_string(points_q.size()) + ")");
  }
  if (!weights.empty() && weights.size() != points_p.size()) {
    return Fail(AlignmentStatus::kInvalidInput, "weights and points differ in size");
  }
  const auto weight = [&](size_t n) { return weights.empty() ? 1.0 : weights[n]; };

  double weight_sum = 0.0;
  int weighted_pairs = 0;
  Eigen::Vector3d centroid_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid_q = Eigen::Vector3d::Zero();
  for (size_t n = 0; n < points_p.size(); ++n) {
    const double w = weight(n);
    if (!std::isfinite(w) || w < 0.0) {
      return Fail(AlignmentStatus::kInvalidInput,
                  "weight " + std::to_string(n) + " is negative or not finite");
    }
    if (w == 0.0) continue;
    ++weighted_pairs;
    weight_sum += w;
    centroid_p += w * points_p[n];
    centroid_q += w * points_q[n];
  }
  if (weighted_pairs < 3) {
    return Fail(AlignmentStatus::kTooFewPoints,
                std::to_string(weighted_pairs) + " weighted point pairs, 3 needed");
  }
  centroid_p /= weight_sum;
  centroid_q /= weight_sum;

  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();  // k of NOTES.md 4.2.
  double moment_p = 0.0, moment_q = 0.0;            // Traces of the two scatter matrices.
  for (size_t n = 0; n < points_p.size(); ++n) {
    const double w = weight(n);
    if (w == 0.0) continue;
    const Eigen::Vector3d p = points_p[n] - centroid_p;
    const Eigen::Vector3d q = points_q[n] - centroid_q;
    cross.noalias() += (w * p) * q.transpose();
    moment_p += w * p.squaredNorm();
    moment_q += w * q.squaredNorm();
  }

  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(HornMatrix(cross));
  const Eigen::Vector4d& eigenvalues = solver.eigenvalues();  // Ascending.
  if (!(eigenvalues(3) - eigenvalues(2) >
        kMinRelativeEigenvalueGap * std::sqrt(moment_p * moment_q))) {
    return Fail(AlignmentStatus::kDegenerate, "points are collinear or coincident");
  }
  const Eigen::Vector4d q = solver.eigenvectors().col(3);  // Largest eigenvalue last.
  const Eigen::Quaterniond rotation(q(0), q(1), q(2), q(3));

  HornAlignment result;
  result.status = AlignmentStatus::kOk;
  result.q_from_p.rotation = rotation.normalized().toRotationMatrix();
  result.q_from_p.translation = centroid_q - result.q_from_p.rotation * centroid_p;
  double squared_error = 0.0;
  for (size_t n = 0; n < points_p.size(); ++n) {
    squared_error += weight(n) * (points_q[n] - result.q_from_p * points_p[n]).squaredNorm();
  }
  result.rms_residual = std::sqrt(squared_error / weight_sum);
  return result;
}

}  // namespace facecap
