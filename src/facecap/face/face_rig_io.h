#pragma once

// The face rig file (OpenCV FileStorage YAML) that places muscles and markers on a head mesh:
//
//   %YAML:1.0
//   ---
//   max_marker_distance_mm: 2.0       # optional; markers farther from the surface are rejected
//   muscles:                          # Waters linear muscles (muscle_rig.h), face frame, mm
//     - { name: zygomatic_major_left, attachment_mm: [ 60, -24, 52 ], insertion_mm: [...],
//         zone_angle_rad: 0.4, falloff_start_mm: 50, falloff_end_mm: 70, strength_mm: 10 }
//   jaw: { hinge_mm: [ 0, -30, -8 ], axis: [ 1, 0, 0 ], max_angle_rad: 0.35, lip_line_y_mm: -68,
//          mouth_half_width_mm: 24, ... }            # fields of Jaw; omitted ones take defaults
//   eyelids:
//     - { name: eyelid_left, center_mm: [ 32, 0, 66 ], half_width_mm: 12.5, ... }
//     - { name: eyelid_right, ... }                  # fields of Eyelid
//   markers:
//     - { name: brow_left_inner, group: brow_left, role: inner, diameter_mm: 6,
//         position_mm: [ 14, 24, 86 ] }             # snapped to the nearest surface point
//
// Reading checks every muscle (CheckMuscleRig) and rejects a marker farther than
// max_marker_distance_mm from the mesh, naming it.

#include <filesystem>
#include <string>

#include "facecap/face/face_model.h"

namespace facecap {

constexpr double kDefaultMaxMarkerDistanceMm = 2.0;

// Parses rig text (`name` is the file name used in messages) for the given mesh.
void ParseFaceRig(const std::string& text, const std::string& name, const Mesh& mesh,
                  MuscleRig& muscles, MarkerLayout& layout);

// Writes the model's rig (markers as their positions on the neutral mesh), atomically with 17
// significant digits.
void WriteFaceRig(const FaceModel& model, const std::filesystem::path& path);

}  // namespace facecap
