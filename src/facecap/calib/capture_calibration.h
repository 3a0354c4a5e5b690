#pragma once

// From a capture folder (capture_reader.h) to a calibrated rig: detects the board in every
// image and runs CalibrateRig.

#include <filesystem>

#include "facecap/calib/board.h"
#include "facecap/calib/rig_calibration.h"

namespace facecap {

// Throws facecap::Error (kBadInput) naming the camera and files: cameras with different image
// counts, images of different sizes within one camera, unreadable images, and everything
// CalibrateRig rejects. `progress` draws a progress bar over the images on stderr.
RigCalibration CalibrateCaptureFolder(const std::filesystem::path& dir, const BoardSpec& board,
                                      const RigCalibrationOptions& options = {},
                                      bool progress = false);

}  // namespace facecap
