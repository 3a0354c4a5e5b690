#pragma once

// calibration_report.json (issue 6), written beside the rig: overall and per-camera RMS
// reprojection error after the joint adjustment, views used and rejected (with reasons),
// intrinsics and distortion, and every pair's baseline and angle between optical axes; with a
// truth rig, the calibration's accuracy against it (rig_accuracy.h).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>

#include "facecap/calib/board.h"
#include "facecap/calib/rig_accuracy.h"
#include "facecap/calib/rig_calibration.h"

namespace facecap {

// {"board", "rms_px", "outlier_corners", "bundle_adjustment": {...},
//  "cameras": [{"name", "rms_px", "views_used", "views_rejected": [{"image", "reason"}],
//               "views": [{"image", "corners", "rms_px", "max_px"}] (per used view),
//               "corners_used", "outlier_corners", "single_camera_rms_px", "k3_estimated",
//               "k3_evidence", "image_width", "image_height", "fx", "fy", "cx", "cy",
//               "dist": [k1, k2, p1, p2, k3]}],
//  "pairs": [{"cameras": [a, b], "baseline_mm", "axis_angle_deg"}],
//  "truth": RigAccuracyJson, when `accuracy_against_truth` is given}
nlohmann::json CalibrationReportJson(const RigCalibration& calibration, const BoardSpec& board,
                                     const RigAccuracy* accuracy_against_truth = nullptr);

// Written atomically (util/atomic_file.h).
void WriteCalibrationReport(const RigCalibration& calibration, const BoardSpec& board,
                            const std::filesystem::path& path,
                            const RigAccuracy* accuracy_against_truth = nullptr);

// A short table for a person: one line per camera, one per pair, then the rejected views.
void PrintCalibrationReport(const RigCalibration& calibration, std::ostream& out);

}  // namespace facecap
