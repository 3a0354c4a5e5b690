#pragma once

// rig.yaml (DESIGN.md, Contracts): OpenCV FileStorage YAML, readable by cv::FileStorage. A
// top-level sequence `cameras`, each a map with `name`, `image_width`, `image_height`, `K` (3x3),
// `dist` (1x5: k1 k2 p1 p2 k3), `R` (3x3) and `t` (3x1, mm) as opencv-matrix, with
// x_cam = R x_rig + t. Other keys may follow and are ignored.

#include <filesystem>

#include "facecap/camera/rig.h"

namespace facecap {

// Reads and validates (ValidateRig) a rig file; throws facecap::Error (kBadInput) naming the
// file, the camera and the field.
Rig ReadRig(const std::filesystem::path& path);

// Writes atomically; doubles are written with 17 significant digits, so ReadRig gives back
// exactly the same numbers.
void WriteRig(const Rig& rig, const std::filesystem::path& path);

}  // namespace facecap
