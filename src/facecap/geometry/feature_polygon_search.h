#pragma once

// The knowledge-based recovery searches of NOTES.md 4.3 as plane geometry: which candidate
// points complete the eye's convex quadrangle and the mouth's convex hexagon. The points are
// face-frame positions projected onto the x-y plane (ProjectOntoFacePlane); the tracker
// chooses the candidates (unmatched detections near the eye or the mouth).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>

namespace facecap {

struct EyeLids {
  int upper = -1;  // Index into the candidates.
  int lower = -1;
  double perimeter = 0.0;  // Of the quadrangle canthus_a, upper, canthus_b, lower.
};

// Eye recovery (NOTES.md 4.3): among the candidates, the pair (upper above the line through the
// canthi, lower below it; above: toward +y) that forms with the two canthi the convex
// quadrangle canthus_a, upper, canthus_b, lower of smallest perimeter. None when no pair forms
// a convex quadrangle. Time O(candidates^2).
std::optional<EyeLids> FindEyeLids(const Eigen::Vector2d& canthus_a,
                                   const Eigen::Vector2d& canthus_b,
                                   std::span<const Eigen::Vector2d> candidates);

enum class PolygonOrientation { kAny, kCounterClockwise, kClockwise };

struct MouthSearchOptions {
  // The angles at the vertices that are not mouth corners must exceed this (the paper: 90 deg).
  double min_non_corner_angle_rad = M_PI / 2;
  // The order A..F must run this way round (seen from the front, NOTES.md 4.3): fixing it
  // keeps a mirrored labelling, with the same perimeter, from competing with the right one.
  PolygonOrientation orientation = PolygonOrientation::kAny;
  // Bound on the search: candidates^missing assignments are tried.
  int max_candidates = 12;

  void Check() const;  // Throws facecap::Error (kBadInput) when a value is out of range.
};

// Mouth vertices in the paper's order (Fig. 5): A, B on one lip, C a mouth corner, D, E on the
// other lip, F the other corner; the angles at A, B, D, E (FAB, ABC, CDE, DEF) exceed 90 deg.
constexpr std::array<bool, 6> kMouthVertexIsCorner = {false, false, true, false, false, true};

struct MouthHexagon {
  // For each vertex A..F: the candidate index that fills it, or -1 where it was found already.
  std::array<int, 6> candidate_for_vertex = {-1, -1, -1, -1, -1, -1};
  double perimeter = 0.0;
  // True when another assignment reaches the same largest perimeter (to 1e-9 relative), as
  // the half-turn relabelling does when no vertex was found: the labels are then not
  // determined by the geometry alone.
  bool ambiguous = false;
};

// Mouth recovery (NOTES.md 4.3): the vertices already found (by prediction) stay; the missing
// ones are filled by distinct candidates so that A..F form a convex hexagon, in the required
// orientation, whose non-corner angles exceed the minimum; of these, the largest perimeter.
// None when no assignment qualifies or there are more candidates than options allow.
std::optional<MouthHexagon> FindMouthHexagon(
    const std::array<std::optional<Eigen::Vector2d>, 6>& found_vertices,
    std::span<const Eigen::Vector2d> candidates, const MouthSearchOptions& options = {});

}  // namespace facecap
