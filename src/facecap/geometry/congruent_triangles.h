#pragma once

// The largest congruent triangle (NOTES.md 4.2, Case 2 of 4.4): when the kinematic prediction
// fails, correspondences between the previous frame's labelled markers and the current frame's
// reconstructed points are unknown. A triangle of reference points and a triangle of current
// points with the same side lengths (within a tolerance) are taken as the same three markers,
// and the pose follows from them by Horn's method. The largest such triangle is used, because a
// small one turns the markers' noise into a large rotation error.

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>

#include "facecap/geometry/rigid3.h"

namespace facecap {

struct CongruentTriangleOptions {
  // Two sides are congruent when their lengths differ by at most this (mm).
  double side_tolerance_mm = 1.5;
  // Triangles with a side shorter than this (mm) are not used: their pose is inaccurate.
  double min_side_mm = 10.0;
  // A triangle pair is accepted when its pose maps at least this many reference points within
  // support_radius_mm of a current point (the triangle's own three count). 3 accepts the
  // largest congruent triangle as it is, as the paper does; more rejects chance congruences.
  int min_support = 3;
  double support_radius_mm = 3.0;
  // Bounds on the search (time grows with the cube of the point counts).
  int max_reference_points = 40;
  int max_current_points = 80;

  void Check() const;  // Throws facecap::Error (kBadInput) when a value is out of range.
};

enum class CongruentTriangleStatus {
  kFound,
  kNotFound,       // No congruent triangle pair (with enough support).
  kTooFewPoints,   // Fewer than 3 points on either side.
  kTooManyPoints,  // More points than the options allow.
};

struct CongruentTriangleMatch {
  CongruentTriangleStatus status = CongruentTriangleStatus::kNotFound;
  std::string message;
  // reference_indices[v] corresponds to current_indices[v], v = 0, 1, 2.
  std::array<int, 3> reference_indices = {-1, -1, -1};
  std::array<int, 3> current_indices = {-1, -1, -1};
  double reference_area_mm2 = 0.0;  // The size the search maximises.
  Rigid3 current_from_reference;    // Horn's pose from the three pairs.
  double rms_residual_mm = 0.0;     // Horn's residual on the three pairs.
  int support = 0;                  // Reference points the pose maps onto current points.

  bool found() const { return status == CongruentTriangleStatus::kFound; }
};

// Largest congruent triangle (NOTES.md 4.2): over all triangles of `reference_points` and of
// `current_points` whose three sides agree pairwise within side_tolerance_mm (under some
// vertex correspondence), with every side >= min_side_mm and at least min_support supporting
// points, the one of largest reference area (ties: smaller Horn residual), with its Horn pose
// current_from_reference. Area rather than perimeter, since a long thin triangle leaves the
// rotation about its long side poorly determined. Pruned: reference triangles are taken from a
// heap by decreasing area, stopping at the first that matches (no sort of them all), and the
// current triangles congruent to one are found from each point's neighbours sorted by distance
// (none are enumerated). Preconditions: options valid.
CongruentTriangleMatch FindLargestCongruentTriangle(
    std::span<const Eigen::Vector3d> reference_points,
    std::span<const Eigen::Vector3d> current_points, const CongruentTriangleOptions& options = {});

}  // namespace facecap
