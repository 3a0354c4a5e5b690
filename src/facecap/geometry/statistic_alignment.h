#pragma once

// The paper's statistic method (NOTES.md 4.2, Case 3 of 4.4): the rigid motion between two
// point clouds without known correspondences, from the principal axes of their scatter
// matrices. It needs the same physical points in both clouds (a few missing ones shift the
// centroid and tilt the axes), and fails when two principal moments are nearly equal, since
// the axes in that plane are then undetermined; both are reported, not hidden.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>

#include "facecap/geometry/horn_alignment.h"
#include "facecap/geometry/rigid3.h"

namespace facecap {

struct StatisticAlignmentOptions {
  // Smallest accepted gap between neighbouring principal moments of either scatter matrix,
  // relative to the largest: below it the axes (and so R) are not determined by the data.
  double min_relative_moment_gap = 0.02;

  void Check() const;  // Throws facecap::Error (kBadInput) when a value is out of range.
};

struct StatisticAlignment {
  AlignmentStatus status = AlignmentStatus::kInvalidInput;
  std::string message;  // Why, when status is not kOk.
  Rigid3 q_from_p;
  // RMS distance from each R p + t to its nearest point of Q, in the points' unit (mm).
  double nearest_neighbour_rms = 0.0;
  // The smallest relative gap between neighbouring principal moments of P and Q.
  double relative_moment_gap = 0.0;

  bool ok() const { return status == AlignmentStatus::kOk; }
};

// Statistic method (NOTES.md 4.2): M_p, M_q the scatter matrices about the centroids m_p, m_q;
// U_x, U_y their eigenvector matrices (columns by ascending moment); R = U_y D U_x^T, with D one
// of the four sign matrices diag(+-1, +-1, +-1) that make det R = +1; t = m_q - R m_p.
// The sign is chosen as the one whose R p + t lies nearest Q (nearest-neighbour RMS), since
// correspondences are unknown. Preconditions: at least 4 points in each cloud, not coplanar
// in the moment-gap sense of `options`.
StatisticAlignment AlignStatistic(std::span<const Eigen::Vector3d> points_p,
                                  std::span<const Eigen::Vector3d> points_q,
                                  const StatisticAlignmentOptions& options = {});

// As AlignStatistic, but the sign is chosen as the one whose rotation is nearest (smallest
// angle) to `previous_q_from_p`, for tracking where the previous frame's pose is known.
StatisticAlignment AlignStatisticNear(std::span<const Eigen::Vector3d> points_p,
                                      std::span<const Eigen::Vector3d> points_q,
                                      const Rigid3& previous_q_from_p,
                                      const StatisticAlignmentOptions& options = {});

// As AlignStatisticNear, on the parts of the two clouds that can be the same points: the points
// of P that `guess_q_from_p` maps within `overlap_mm` of a point of Q, and the points of Q within
// `overlap_mm` of a mapped point of P. A guess that misses every point by more than a match
// radius (a pose extrapolated through a fast turn) still tells which parts can correspond,
// whereas the moments of the whole clouds follow what one holds and the other does not: points
// of P that Q lacks, and points of Q far from every point of P. Precondition: overlap_mm > 0.
StatisticAlignment AlignStatisticOverlapping(std::span<const Eigen::Vector3d> points_p,
                                             std::span<const Eigen::Vector3d> points_q,
                                             const Rigid3& guess_q_from_p, double overlap_mm,
                                             const StatisticAlignmentOptions& options = {});

}  // namespace facecap
