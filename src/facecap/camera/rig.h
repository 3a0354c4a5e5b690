#pragma once

// N >= 2 synchronised cameras. Each camera's pose is cam_from_rig (x_cam = R x_rig + t, mm);
// the rig frame is camera 0's frame unless the rig file says otherwise.

#include <string>
#include <vector>

#include "facecap/camera/camera.h"

namespace facecap {

struct Rig {
  std::vector<Camera> cameras;

  int size() const { return static_cast<int>(cameras.size()); }
  // Distance between the centres of cameras i and j, in mm.
  double BaselineMm(int i, int j) const;
  // Angle between the optical axes of cameras i and j, in degrees.
  double AxisAngleDeg(int i, int j) const;
};

// Checks everything the rest of facecap relies on, throwing facecap::Error (kBadInput) that names
// `source` (the file), the camera and the field: at least two cameras, unique non-empty names,
// image size > 0, fx and fy > 0, principal point inside the image, finite numbers, R orthonormal
// with det +1.
void ValidateRig(const Rig& rig, const std::string& source);

}  // namespace facecap
