#include "facecap/pipeline/face_template.h"

#include <algorithm>

namespace facecap {
namespace {

// The layout spells the mouth roles by position (upper_right, ..., corner_right, in the order
// of the paper's hexagon A..F, MouthHexagonRoles); the tracker names them by that order.
MarkerRole RoleOf(const Marker& marker) {
  if (marker.group == kMouthGroup) {
    const std::vector<std::string>& hexagon = MouthHexagonRoles();
    const auto it = std::find(hexagon.begin(), hexagon.end(), marker.role);
    if (it != hexagon.end()) {
      return static_cast<MarkerRole>(static_cast<int>(MarkerRole::kMouthA) +
                                     static_cast<int>(it - hexagon.begin()));
    }
    return MarkerRole::kNone;
  }
  if (marker.group == kEyeLeftGroup || marker.group == kEyeRightGroup) {
    return ParseMarkerRole(marker.role).value_or(MarkerRole::kNone);
  }
  return MarkerRole::kNone;
}

}  // namespace

MarkerTemplate MakeMarkerTemplate(const FaceModel& model, const std::string& source) {
  MarkerTemplate layout;
  layout.markers.reserve(model.layout.markers.size());
  for (const Marker& marker : model.layout.markers) {
    TemplateMarker& out = layout.markers.emplace_back();
    out.name = marker.name;
    out.group = marker.group;
    out.role = RoleOf(marker);
    out.neutral_in_face = MarkerPosition(model.neutral_mesh, model.neutral_mesh.vertices, marker);
  }
  layout.Check(source);
  return layout;
}

}  // namespace facecap
