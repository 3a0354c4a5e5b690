#pragma once

// The tracker's knowledge of the face (paper section 4.3, NOTES.md 4.3-4.4): every marker's name,
// the group it belongs to, its role within the eye quadrangle or the mouth hexagon, and its
// position on the neutral face in the face frame (DESIGN.md: x toward the subject's left, y up,
// z out of the face, mm). The initial stage labels the first frame's points with these names,
// the rigid group gives the head pose, and the roles drive the knowledge-based recovery.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace facecap {

// The roles the knowledge-based recovery needs; every other marker has kNone.
// The mouth hexagon is the paper's A..F (Fig. 5) in order around the mouth: A, B on one lip, C a
// corner, D, E on the other lip, F the other corner, so that the angles checked by the paper
// (ABC, CDE, DEF, FAB) are those at the four lip markers B, D, E, A.
enum class MarkerRole {
  kNone,
  kInnerCanthus,
  kOuterCanthus,
  kUpperLid,
  kLowerLid,
  kMouthA,
  kMouthB,
  kMouthC,
  kMouthD,
  kMouthE,
  kMouthF,
};

// "none", "inner_canthus", ..., "mouth_a", ...: the spelling of layout files and reports.
std::string_view MarkerRoleName(MarkerRole role);
// The role of `name` (as MarkerRoleName spells it), or nullopt.
std::optional<MarkerRole> ParseMarkerRole(std::string_view name);

// Group names with a meaning for the tracker; other groups (brow_left, cheek_right, chin, ...)
// are free text and tracked like any non-rigid marker.
inline constexpr std::string_view kRigidGroup = "rigid";
inline constexpr std::string_view kEyeLeftGroup = "eye_left";
inline constexpr std::string_view kEyeRightGroup = "eye_right";
inline constexpr std::string_view kMouthGroup = "mouth";

struct TemplateMarker {
  std::string name;
  std::string group;
  MarkerRole role = MarkerRole::kNone;
  Eigen::Vector3d neutral_in_face = Eigen::Vector3d::Zero();
};

// Indices (into MarkerTemplate::markers) of one eye's four markers.
struct EyeMarkers {
  int inner_canthus = -1;
  int outer_canthus = -1;
  int upper_lid = -1;
  int lower_lid = -1;
};

enum class Side { kLeft, kRight };  // The subject's left and right.

struct MarkerTemplate {
  std::vector<TemplateMarker> markers;

  int size() const { return static_cast<int>(markers.size()); }
  // Index of the marker called `name`, or -1.
  int IndexOf(std::string_view name) const;
  std::vector<int> RigidIndices() const;
  std::vector<Eigen::Vector3d> NeutralPositions() const;
  // The eye's four markers, or nullopt when the template does not have all four with their roles.
  std::optional<EyeMarkers> Eye(Side side) const;
  // The mouth hexagon A..F, or nullopt when the template lacks one of the six roles.
  std::optional<std::array<int, 6>> MouthHexagon() const;
  // Distance between the eye's lids on the neutral face (d_e of NOTES.md 5.2).
  double NeutralLidDistance(const EyeMarkers& eye) const;

  // Throws facecap::Error (kBadInput) naming `source` and the marker when a name is empty or
  // repeated, a position is not finite, fewer than 4 rigid markers are given (no head pose), a
  // role appears twice within its group, an eye or mouth role is outside its group, or an eye or
  // the mouth has some but not all of its roles.
  void Check(const std::string& source) const;
};

}  // namespace facecap
