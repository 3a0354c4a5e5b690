#pragma once

// Markers of a feature keep their order up and down in the face plane (NOTES.md 4.3's knowledge
// of the eye and the mouth): the upper lip above the lower lip, the canthi above the lower lid,
// whatever the expression, while a prediction carried off through a fast turn or a hidden stretch
// can give a marker the point of a neighbour at another height.

#include <Eigen/Core>
#include <span>

namespace facecap {

// `now` and `neutral`: positions in the face plane (ProjectOntoFacePlane, y up); `side_of`: +1
// for a marker of the upper part, -1 of the lower, 0 for one not compared. False when a marker
// of each part now lies less far above the other than `min_gap_share` of their neutral gap in
// height (or below it); true otherwise. Throws facecap::Error (kBadInput) when the spans differ
// in size.
bool KeepsOrderUpAndDown(std::span<const Eigen::Vector2d> now,
                         std::span<const Eigen::Vector2d> neutral, std::span<const int> side_of,
                         double min_gap_share);

}  // namespace facecap
