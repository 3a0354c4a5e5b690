#pragma once

// The mouth's markers keep their order around the mouth (NOTES.md 4.3's knowledge of the mouth:
// a convex hexagon, the lips above and below the corners). Where every lip marker is lost through
// a fast turn while the mouth closes (stress seed 14, frames 269-272: the lips 20 mm apart, then
// 8), the predictions of the upper lip fall on the lower lip's points, and the gated matches and
// the lost groups' offsets then give each lip the other's points: the hexagon through the
// markers' points winds the other way. Such a labelling is not kept, nor one with only two of the
// markers where an upper lip marker sits at the height of a lower lip's (the same frames, once
// Case 3 served them: one lip marker on the other lip's point, and one on its own).

#include <Eigen/Core>
#include <span>

namespace facecap {

struct MouthWindingOptions {
  // The markers' points must enclose at least this share of the area that the same markers
  // enclose on the neutral face, winding the same way: an open mouth encloses more, a mouth
  // turned inside out a negative share, and lips given each other's points (or one point for
  // two markers) little.
  double min_area_share = 0.25;
  // Only where the markers with a point enclose at least this much on the neutral face (mm^2):
  // both lips over some width. Three markers of one lip and a corner lie nearly on a line, whose
  // winding the noise decides.
  double min_neutral_area_mm2 = 50.0;
  // A marker of each lip keeps the order up and down, apart by at least this share of their
  // neutral gap in height: the jaw only widens it, and pressed lips narrow it by a part.
  double min_lip_gap_share = 0.25;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad field.
};

// `now` and `neutral`: the positions in the face plane (ProjectOntoFacePlane, y up) of the mouth
// markers that hold a point, in the hexagon's order, now and on the neutral face; `lip_of`, when
// given, the lip of each (+1 one lip, -1 the other, 0 a corner: the hexagon's A, B and D, E,
// marker_template.h). False when a marker of each lip now lies less far apart in height than
// min_lip_gap_share of their neutral gap, or the other way up (a corner may rise above the lips
// in a smile and is not compared); or when there are three or more, they enclose at least
// min_neutral_area_mm2 on the neutral face, and now enclose less than min_area_share of that, or
// wind the other way; true otherwise. Throws facecap::Error (kBadInput) when the spans differ in
// size.
bool MouthKeepsItsWinding(std::span<const Eigen::Vector2d> now,
                          std::span<const Eigen::Vector2d> neutral,
                          std::span<const int> lip_of = {},
                          const MouthWindingOptions& options = {});

}  // namespace facecap
