#pragma once

// How far a calibrated rig is from the truth (issue 6's accuracy figures): a simulated take's
// truth/rig.yaml, or a reference calibration, held against an estimate of the same cameras.

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "facecap/camera/rig.h"
#include "facecap/geometry/rigid3.h"

namespace facecap {

struct CameraAccuracy {
  std::string name;
  double focal_error_percent = 0;  // max of |fx - fx_true| / fx_true, |fy - fy_true| / fy_true
  double principal_point_px = 0;   // |(cx, cy) - (cx, cy)_true|
  // "A ray projected through the estimate and through truth lands within ... anywhere in the
  // image": each pixel of a grid over the whole image (corners included) is back-projected with
  // the truth camera to the working distance, carried into the estimate's rig frame
  // (estimate_from_truth_rig) and projected with the estimated camera; the largest distance from
  // the pixel. Intrinsics, distortion and pose together.
  double model_px = 0;
  // The same in the camera's own frame (intrinsics and distortion alone). A narrow lens cannot
  // tell a principal point shift from a small turn of the camera, which the pose absorbs, so
  // this is about as large as the principal point's error; only model_px is a figure of the rig.
  double lens_px = 0;
};

struct CameraPairAccuracy {
  int camera_a = 0;
  int camera_b = 0;
  double baseline_mm = 0;            // |baseline - true baseline|
  double relative_rotation_deg = 0;  // angle of (R_a R_b^T)(R_a R_b^T)_true^T, cam_from_rig R
};

struct RigAccuracy {
  // The rig frame is camera 0's, so it inherits camera 0's principal point / rotation ambiguity:
  // the rotation about the rig origin that best maps the truth rig's viewing rays onto the
  // estimate's (Kabsch over the image grids of every camera), the gauge freedom of any
  // calibration. Baselines and relative rotations do not depend on it.
  Rigid3 estimate_from_truth_rig;
  std::vector<CameraAccuracy> cameras;
  std::vector<CameraPairAccuracy> pairs;  // Every pair a < b.

  // The largest of each figure over the cameras or pairs.
  double MaxFocalErrorPercent() const;
  double MaxPrincipalPointPx() const;
  double MaxModelPx() const;
  double MaxLensPx() const;
  double MaxBaselineMm() const;
  double MaxRelativeRotationDeg() const;
};

// Throws facecap::Error (kBadInput) when the rigs do not have the same cameras (count, names,
// image sizes) in the same order. `working_distance_mm`: depth along each truth ray at which
// the model difference is measured (the rig's working volume).
RigAccuracy MeasureRigAccuracy(const Rig& truth, const Rig& estimate,
                               double working_distance_mm = 800);

// {"max": {"focal_error_percent", "principal_point_px", "model_px", "lens_px", "baseline_mm",
//          "relative_rotation_deg"},
//  "cameras": [{"name", "focal_error_percent", "principal_point_px", "model_px", "lens_px"}],
//  "pairs": [{"cameras": [a, b], "baseline_mm", "relative_rotation_deg"}]}
nlohmann::json RigAccuracyJson(const RigAccuracy& accuracy);

// One line per camera, one per pair, then the maxima.
void PrintRigAccuracy(const RigAccuracy& accuracy, std::ostream& out);

}  // namespace facecap
