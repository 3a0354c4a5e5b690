#include "facecap/track/marker_template.h"

#include <set>
#include <utility>

#include "facecap/util/error.h"

namespace facecap {
namespace {

constexpr std::array<std::pair<MarkerRole, std::string_view>, 11> kRoleNames = {{
    {MarkerRole::kNone, "none"},
    {MarkerRole::kInnerCanthus, "inner_canthus"},
    {MarkerRole::kOuterCanthus, "outer_canthus"},
    {MarkerRole::kUpperLid, "upper_lid"},
    {MarkerRole::kLowerLid, "lower_lid"},
    {MarkerRole::kMouthA, "mouth_a"},
    {MarkerRole::kMouthB, "mouth_b"},
    {MarkerRole::kMouthC, "mouth_c"},
    {MarkerRole::kMouthD, "mouth_d"},
    {MarkerRole::kMouthE, "mouth_e"},
    {MarkerRole::kMouthF, "mouth_f"},
}};

bool IsEyeRole(MarkerRole role) {
  return role == MarkerRole::kInnerCanthus || role == MarkerRole::kOuterCanthus ||
         role == MarkerRole::kUpperLid || role == MarkerRole::kLowerLid;
}

bool IsMouthRole(MarkerRole role) {
  return role >= MarkerRole::kMouthA && role <= MarkerRole::kMouthF;
}

std::string_view EyeGroup(Side side) {
  return side == Side::kLeft ? kEyeLeftGroup : kEyeRightGroup;
}

int FindRole(const MarkerTemplate& layout, std::string_view group, MarkerRole role) {
  for (int i = 0; i < layout.size(); ++i) {
    if (layout.markers[i].group == group && layout.markers[i].role == role) return i;
  }
  return -1;
}

}  // namespace

std::string_view MarkerRoleName(MarkerRole role) {
  for (const auto& [value, name] : kRoleNames) {
    if (value == role) return name;
  }
  return "none";
}

std::optional<MarkerRole> ParseMarkerRole(std::string_view name) {
  for (const auto& [value, role_name] : kRoleNames) {
    if (role_name == name) return value;
  }
  return std::nullopt;
}

int MarkerTemplate::IndexOf(std::string_view name) const {
  for (int i = 0; i < size(); ++i) {
    if (markers[i].name == name) return i;
  }
  return -1;
}

std::vector<int> MarkerTemplate::RigidIndices() const {
  std::vector<int> indices;
  for (int i = 0; i < size(); ++i) {
    if (markers[i].group == kRigidGroup) indices.push_back(i);
  }
  return indices;
}

std::vector<Eigen::Vector3d> MarkerTemplate::NeutralPositions() const {
  std::vector<Eigen::Vector3d> positions;
  positions.reserve(markers.size());
  for (const TemplateMarker& marker : markers) positions.push_back(marker.neutral_in_face);
  return positions;
}

std::optional<EyeMarkers> MarkerTemplate::Eye(Side side) const {
  const std::string_view group = EyeGroup(side);
  EyeMarkers eye{FindRole(*this, group, MarkerRole::kInnerCanthus),
                 FindRole(*this, group, MarkerRole::kOuterCanthus),
                 FindRole(*this, group, MarkerRole::kUpperLid),
                 FindRole(*this, group, MarkerRole::kLowerLid)};
  if (eye.inner_canthus < 0 || eye.outer_canthus < 0 || eye.upper_lid < 0 || eye.lower_lid < 0) {
    return std::nullopt;
  }
  return eye;
}

std::optional<std::array<int, 6>> MarkerTemplate::MouthHexagon() const {
  std::array<int, 6> hexagon;
  for (int v = 0; v < 6; ++v) {
    hexagon[v] = FindRole(*this, kMouthGroup,
                          static_cast<MarkerRole>(static_cast<int>(MarkerRole::kMouthA) + v));
    if (hexagon[v] < 0) return std::nullopt;
  }
  return hexagon;
}

double MarkerTemplate::NeutralLidDistance(const EyeMarkers& eye) const {
  return (markers[eye.upper_lid].neutral_in_face - markers[eye.lower_lid].neutral_in_face).norm();
}

void MarkerTemplate::Check(const std::string& source) const {
  std::set<std::string> names;
  std::set<std::pair<std::string, MarkerRole>> roles;
  for (int i = 0; i < size(); ++i) {
    const TemplateMarker& marker = markers[i];
    const std::string where = source + ": marker " + std::to_string(i) +
                              (marker.name.empty() ? "" : " '" + marker.name + "'");
    if (marker.name.empty()) throw BadInput(where, "the marker has no name");
    if (!names.insert(marker.name).second) {
      throw BadInput(where, "the name is used twice", "give every marker its own name");
    }
    if (!marker.neutral_in_face.allFinite()) {
      throw BadInput(where, "the neutral position is not finite");
    }
    if (IsEyeRole(marker.role) && marker.group != kEyeLeftGroup && marker.group != kEyeRightGroup) {
      throw BadInput(where, "role '" + std::string(MarkerRoleName(marker.role)) +
                                "' outside the groups eye_left and eye_right (group '" +
                                marker.group + "')");
    }
    if (IsMouthRole(marker.role) && marker.group != kMouthGroup) {
      throw BadInput(where, "role '" + std::string(MarkerRoleName(marker.role)) +
                                "' outside the group mouth (group '" + marker.group + "')");
    }
    if (marker.role != MarkerRole::kNone && !roles.insert({marker.group, marker.role}).second) {
      throw BadInput(where, "role '" + std::string(MarkerRoleName(marker.role)) +
                                "' appears twice in group '" + marker.group + "'");
    }
  }
  // The initial stage and every later frame pose the head by four rigid markers at least
  // (InitialLabellingOptions::min_rigid_labelled, TrackerOptions::min_rigid_matches).
  if (RigidIndices().size() < 4) {
    throw BadInput(
        source,
        "fewer than 4 markers in group 'rigid' (got " + std::to_string(RigidIndices().size()) + ")",
        "the head pose needs at least 4 rigid markers, 6 or more are advised");
  }
  for (const Side side : {Side::kLeft, Side::kRight}) {
    int eye_roles = 0;
    for (const TemplateMarker& marker : markers) {
      eye_roles += marker.group == EyeGroup(side) && IsEyeRole(marker.role) ? 1 : 0;
    }
    if (eye_roles != 0 && eye_roles != 4) {
      throw BadInput(source + ": group '" + std::string(EyeGroup(side)) + "'",
                     "has " + std::to_string(eye_roles) + " of the 4 eye roles",
                     "give the eye inner_canthus, outer_canthus, upper_lid and lower_lid");
    }
  }
  int mouth_roles = 0;
  for (const TemplateMarker& marker : markers) mouth_roles += IsMouthRole(marker.role) ? 1 : 0;
  if (mouth_roles != 0 && mouth_roles != 6) {
    throw BadInput(source + ": group 'mouth'",
                   "has " + std::to_string(mouth_roles) + " of the 6 mouth roles",
                   "give the mouth hexagon mouth_a .. mouth_f");
  }
}

}  // namespace facecap
