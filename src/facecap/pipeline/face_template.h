#pragma once

// The tracker's view of a face model (track/marker_template.h): every layout marker with its
// group, its role in the eye quadrangle or the mouth hexagon, and its position on the neutral
// mesh in the face frame. Template order is layout order, so a tracked marker's index is its
// index in the layout and in the rows of MarkerBasis.

#include "facecap/face/face_model.h"
#include "facecap/track/marker_template.h"

namespace facecap {

// Throws facecap::Error (kBadInput) naming `source` when the template is not usable for
// tracking (MarkerTemplate::Check: fewer than 3 rigid markers, an eye or the mouth incomplete).
MarkerTemplate MakeMarkerTemplate(const FaceModel& model, const std::string& source);

}  // namespace facecap
