#pragma once

// The tracker's template from the face model (face/face_model.h): each layout marker's name,
// group and role, at its position on the neutral mesh in the face frame. The face layout names
// the mouth hexagon's roles by place (upper_right ... corner_right, MouthHexagonRoles() in the
// order A..F); the template names them mouth_a .. mouth_f.

#include "facecap/face/face_model.h"
#include "facecap/track/marker_template.h"

namespace facecap {

// Throws facecap::Error (kBadInput) naming the marker when a role is not one the tracker knows
// or the resulting template fails MarkerTemplate::Check.
MarkerTemplate MarkerTemplateFromFaceModel(const FaceModel& face);

}  // namespace facecap
