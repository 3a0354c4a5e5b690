#pragma once

// `facecap solve MARKERS --out DIR`: the muscle solve of NOTES.md 5.1 from markers another
// capture system already labelled (markers.csv or C3D), so that its users can drive the face
// model. Per frame: the head pose by Horn's method (NOTES.md 4.2) from the layout's rigid markers
// matched by label, the face-frame displacements of every labelled marker from its neutral
// position, then the expression solve (expression_solver.h) and the eye status (NOTES.md 5.2).
//
// Writes head_pose.csv (frame,time_s,rx,ry,rz,tx_mm,ty_mm,tz_mm), muscles.csv, eyes.csv,
// layout.yaml, summary.json, face.glb and report.html, staged and moved into place at the end
// (output_folder.h).

#include <filesystem>
#include <nlohmann/json.hpp>

#include "facecap/face/face_model.h"
#include "facecap/io/marker_trajectories.h"
#include "facecap/pipeline/expression_solver.h"

namespace facecap {

struct SolveMarkersOptions {
  ExpressionSolverOptions solver;
  // markers.csv only: the frame rate when time_s does not give one (a single frame).
  double fps = 30;
  void Check() const;
};

// markers.csv (frame,time_s,marker,x_mm,y_mm,z_mm[,status]) or a C3D file (by extension .c3d).
// Throws facecap::Error (kBadInput) naming the file, line and column.
MarkerTrajectories ReadLabelledMarkers(const std::filesystem::path& path, double fallback_fps);

// Throws facecap::Error (kBadInput) naming the labels that match no layout marker, or saying
// how many rigid markers were found when fewer than 3 (no head pose).
nlohmann::ordered_json SolveMarkers(const std::filesystem::path& markers,
                                    const std::filesystem::path& out, const FaceModel& model,
                                    const SolveMarkersOptions& options = {});

}  // namespace facecap
