#include "facecap/track/face_template.h"

#include "facecap/util/error.h"

namespace facecap {

MarkerTemplate MarkerTemplateFromFaceModel(const FaceModel& face) {
  const std::vector<std::string>& mouth_roles = MouthHexagonRoles();
  MarkerTemplate layout;
  for (const Marker& marker : face.layout.markers) {
    TemplateMarker entry;
    entry.name = marker.name;
    entry.group = marker.group;
    entry.neutral_in_face = MarkerPosition(face.neutral_mesh, face.neutral_mesh.vertices, marker);
    if (marker.group == kMouthGroup && !marker.role.empty()) {
      for (size_t v = 0; v < mouth_roles.size(); ++v) {
        if (marker.role == mouth_roles[v]) {
          entry.role = static_cast<MarkerRole>(static_cast<int>(MarkerRole::kMouthA) + v);
        }
      }
      if (entry.role == MarkerRole::kNone) {
        throw BadInput("marker layout: marker '" + marker.name + "'",
                       "mouth role '" + marker.role + "' is not one of the hexagon's");
      }
    } else if (!marker.role.empty() && marker.role != "none") {
      const std::optional<MarkerRole> role = ParseMarkerRole(marker.role);
      // Roles the tracker has no use for (a brow's "inner", say) leave the marker a plain one.
      if (role && *role < MarkerRole::kMouthA) entry.role = *role;
    }
    layout.markers.push_back(std::move(entry));
  }
  layout.Check("marker layout");
  return layout;
}

}  // namespace facecap
