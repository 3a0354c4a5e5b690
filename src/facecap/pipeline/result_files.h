#pragma once

// The result files `facecap track` and `facecap solve` share (DESIGN.md, Contracts; the columns
// of a simulated take's truth/ so that any result is held against truth): muscles.csv and
// face.glb from the per-frame expressions, the stills of the report at key events.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "facecap/face/face_model.h"
#include "facecap/geometry/rigid3.h"
#include "facecap/io/report_page.h"

namespace facecap {

// One frame's expression and head pose, as the result files need them.
struct SolvedFrame {
  int frame = 0;
  double time_s = 0;
  bool has_pose = false;
  Rigid3 rig_from_face;
  bool has_expression = false;
  // ContractionNames order (muscles, mouth_open, eyelid_left, eyelid_right); NaN where unknown.
  Eigen::VectorXd contractions;
  double fit_residual_mm = 0;
};

// muscles.csv: frame,time_s,<contraction names>,fit_residual_mm; frames with an expression.
void WriteMusclesCsv(const std::filesystem::path& path, const std::vector<std::string>& names,
                     const std::vector<SolvedFrame>& frames);

// head_pose.csv without the tracker's case column (facecap solve): truth's columns
// frame,time_s,rx,ry,rz,tx_mm,ty_mm,tz_mm; frames with a pose.
void WritePoseCsv(const std::filesystem::path& path, const std::vector<SolvedFrame>& frames);

// face.glb (io/animated_glb.h): the model's neutral mesh with one morph target per contraction
// entry (the linear deformation at unit contraction, NOTES.md 5.1: every muscle, the mouth
// opening and both eyelids), weights = the contractions per frame, the head's motion =
// rig_from_face. A frame without an expression or pose holds the last known one.
void WriteFaceGlb(const FaceModel& model, const std::vector<SolvedFrame>& frames,
                  double frame_rate_hz, const std::filesystem::path& path);

// The frames worth a still in the report: peak contraction, the deepest blink, the widest mouth,
// the fastest head turn, and the take's truth/events.csv events when given (at most `limit`).
std::vector<ReportStill> KeyEventStills(const std::vector<std::string>& names,
                                        const std::vector<SolvedFrame>& frames,
                                        const std::filesystem::path& truth_dir, int limit = 8);

}  // namespace facecap
