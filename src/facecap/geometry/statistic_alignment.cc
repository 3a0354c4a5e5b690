#include "facecap/geometry/statistic_alignment.h"

#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "facecap/geometry/rotation.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

struct PrincipalAxes {
  Eigen::Vector3d centroid;
  Eigen::Matrix3d axes;     // Columns: eigenvectors by ascending moment.
  double relative_gap = 0;  // min(l2 - l1, l3 - l2) / l3.
};

// The paper diagonalises with the Jacobi method; Eigen's self-adjoint solver (Householder
// tridiagonalisation + implicit symmetric QR) gives the same eigenvectors to rounding, up to the
// sign this file resolves, and is the library's tested routine. The iterative solver, not
// computeDirect's closed form, because the closed form loses digits as moments approach each
// other and the gap test below must see the true gap.
PrincipalAxes ComputePrincipalAxes(std::span<const Eigen::Vector3d> points) {
  PrincipalAxes result;
  result.centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& point : points) result.centroid += point;
  result.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& point : points) {
    const Eigen::Vector3d centred = point - result.centroid;
    scatter += centred * centred.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  const Eigen::Vector3d moments = solver.eigenvalues();
  result.axes = solver.eigenvectors();
  result.relative_gap =
      moments(2) > 0 ? std::min(moments(1) - moments(0), moments(2) - moments(1)) / moments(2) : 0;
  return result;
}

double NearestNeighbourRms(std::span<const Eigen::Vector3d> points_p,
                           std::span<const Eigen::Vector3d> points_q, const Rigid3& q_from_p) {
  double sum = 0.0;
  for (const Eigen::Vector3d& point_p : points_p) {
    const Eigen::Vector3d mapped = q_from_p * point_p;
    double nearest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& point_q : points_q) {
      nearest = std::min(nearest, (point_q - mapped).squaredNorm());
    }
    sum += nearest;
  }
  return std::sqrt(sum / static_cast<double>(points_p.size()));
}

// Picks among the four proper sign choices the one with the smallest `cost`.
template <typename Cost>
StatisticAlignment Align(std::span<const Eigen::Vector3d> points_p,
                         std::span<const Eigen::Vector3d> points_q,
                         const StatisticAlignmentOptions& options, const Cost& cost) {
  options.Check();
  StatisticAlignment result;
  if (points_p.size() < 4 || points_q.size() < 4) {
    result.status = AlignmentStatus::kTooFewPoints;
    result.message = "the statistic method needs at least 4 points in each cloud";
    return result;
  }
  const PrincipalAxes axes_p = ComputePrincipalAxes(points_p);
  const PrincipalAxes axes_q = ComputePrincipalAxes(points_q);
  result.relative_moment_gap = std::min(axes_p.relative_gap, axes_q.relative_gap);
  if (!(result.relative_moment_gap >= options.min_relative_moment_gap)) {
    result.status = AlignmentStatus::kDegenerate;
    result.message = "two principal moments are nearly equal (relative gap " +
                     std::to_string(result.relative_moment_gap) +
                     "): the principal axes are undetermined";
    return result;
  }

  // det(U_y D U_x^T) = det U_y det D det U_x; the first two signs are free, the third follows.
  const double base_sign = axes_q.axes.determinant() * axes_p.axes.determinant();
  double best_cost = std::numeric_limits<double>::infinity();
  for (const std::array<double, 2> signs : {std::array{1.0, 1.0}, std::array{1.0, -1.0},
                                            std::array{-1.0, 1.0}, std::array{-1.0, -1.0}}) {
    const Eigen::Vector3d d(signs[0], signs[1], base_sign * signs[0] * signs[1]);
    Rigid3 q_from_p;
    q_from_p.rotation = axes_q.axes * d.asDiagonal() * axes_p.axes.transpose();
    q_from_p.translation = axes_q.centroid - q_from_p.rotation * axes_p.centroid;
    const double candidate_cost = cost(q_from_p);
    if (candidate_cost < best_cost) {
      best_cost = candidate_cost;
      result.q_from_p = q_from_p;
    }
  }
  result.status = AlignmentStatus::kOk;
  result.nearest_neighbour_rms = NearestNeighbourRms(points_p, points_q, result.q_from_p);
  return result;
}

}  // namespace

void StatisticAlignmentOptions::Check() const {
  if (!(min_relative_moment_gap >= 0.0 && min_relative_moment_gap < 1.0)) {
    throw BadInput("StatisticAlignmentOptions: field 'min_relative_moment_gap'",
                   "must be in [0, 1) (got " + std::to_string(min_relative_moment_gap) + ")");
  }
}

StatisticAlignment AlignStatistic(std::span<const Eigen::Vector3d> points_p,
                                  std::span<const Eigen::Vector3d> points_q,
                                  const StatisticAlignmentOptions& options) {
  return Align(points_p, points_q, options, [&](const Rigid3& q_from_p) {
    return NearestNeighbourRms(points_p, points_q, q_from_p);
  });
}

StatisticAlignment AlignStatisticNear(std::span<const Eigen::Vector3d> points_p,
                                      std::span<const Eigen::Vector3d> points_q,
                                      const Rigid3& previous_q_from_p,
                                      const StatisticAlignmentOptions& options) {
  const Eigen::Quaterniond previous = previous_q_from_p.RotationQuaternion();
  return Align(points_p, points_q, options, [&](const Rigid3& q_from_p) {
    return RotationAngleBetween(previous, q_from_p.RotationQuaternion());
  });
}

StatisticAlignment AlignStatisticOverlapping(std::span<const Eigen::Vector3d> points_p,
                                             std::span<const Eigen::Vector3d> points_q,
                                             const Rigid3& guess_q_from_p, double overlap_mm,
                                             const StatisticAlignmentOptions& options) {
  if (!(overlap_mm > 0) || !std::isfinite(overlap_mm)) {
    throw BadInput("statistic method: overlap_mm",
                   "must be finite and > 0 (got " + std::to_string(overlap_mm) + ")");
  }
  std::vector<Eigen::Vector3d> mapped_p;
  mapped_p.reserve(points_p.size());
  for (const Eigen::Vector3d& point_p : points_p) mapped_p.push_back(guess_q_from_p * point_p);
  const double overlap2 = overlap_mm * overlap_mm;
  std::vector<char> q_overlaps(points_q.size(), 0);
  std::vector<Eigen::Vector3d> overlap_p, overlap_q;
  for (size_t i = 0; i < points_p.size(); ++i) {
    bool overlaps = false;
    for (size_t j = 0; j < points_q.size(); ++j) {
      if ((points_q[j] - mapped_p[i]).squaredNorm() > overlap2) continue;
      overlaps = true;
      q_overlaps[j] = 1;
    }
    if (overlaps) overlap_p.push_back(points_p[i]);
  }
  for (size_t j = 0; j < points_q.size(); ++j) {
    if (q_overlaps[j]) overlap_q.push_back(points_q[j]);
  }
  return AlignStatisticNear(overlap_p, overlap_q, guess_q_from_p, options);
}

}  // namespace facecap
