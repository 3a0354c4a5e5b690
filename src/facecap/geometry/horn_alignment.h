#pragma once

// Absolute orientation in closed form with unit quaternions (Horn 1987, as cited by the paper's
// Kanatani [1]; NOTES.md 4.2): the rigid motion q = R p + t that best maps one point set onto
// another with known correspondences. Used by the tracker for the final head pose from all
// matched rigid markers and for the pose from a congruent triangle (Case 2).

#include <Eigen/Core>
#include <span>
#include <string>

#include "facecap/geometry/rigid3.h"

namespace facecap {

enum class AlignmentStatus {
  kOk,
  kInvalidInput,  // Sizes differ, or a weight is negative or not finite.
  kTooFewPoints,  // Fewer than 3 pairs with positive weight.
  kDegenerate,    // Collinear (or coincident) points: the rotation about the line is free.
};

struct HornAlignment {
  AlignmentStatus status = AlignmentStatus::kInvalidInput;
  std::string message;  // Why, when status is not kOk.
  Rigid3 q_from_p;      // Identity unless status is kOk.
  // sqrt(sum w_n |q_n - (R p_n + t)|^2 / sum w_n), in the points' unit (mm).
  double rms_residual = 0.0;

  bool ok() const { return status == AlignmentStatus::kOk; }
};

// Horn's method (NOTES.md 4.2): m_p, m_q the weighted centroids, k = sum w_n (p_n - m_p)(q_n -
// m_q)^T, R from the unit eigenvector of the largest eigenvalue of Horn's symmetric 4x4 matrix
// N(k), t = m_q - R m_p; minimises sum w_n |q_n - (R p_n + t)|^2 over proper rotations, so a
// reflection is never returned. Preconditions: points_p.size() == points_q.size(); weights empty
// (all 1) or of the same size, each >= 0. Fewer than 3 weighted pairs or collinear points give a
// status, not an exception.
HornAlignment AlignHorn(std::span<const Eigen::Vector3d> points_p,
                        std::span<const Eigen::Vector3d> points_q,
                        std::span<const double> weights = {});

}  // namespace facecap
