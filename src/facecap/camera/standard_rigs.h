#pragma once

// Built-in rigs for simulation and the demo. The rig frame is camera 0's frame.

#include "facecap/camera/rig.h"

namespace facecap {

struct StandardRigOptions {
  int image_width = 640;
  int image_height = 480;
  double focal_px = 1200;
  // Distance from the cameras to the point they all aim at (the face), in mm.
  double face_distance_mm = 800;
  // Mild barrel distortion, slightly different per camera as real lenses are.
  bool distortion = true;

  void Check() const;  // Throws facecap::Error (kBadInput) naming the bad option.
};

// The paper's rig (NOTES.md section 2): cameras A and B 400 mm apart horizontally, C 200 mm above
// their midpoint, all aimed at a face `face_distance_mm` in front of the midpoint of A and B.
Rig MakePaperRig(const StandardRigOptions& options = {});

// `count` >= 2 cameras on a horizontal arc around the face, 28 degrees apart (at most 100 in
// all), every other one raised 150 mm so that the epipolar lines of different pairs differ.
Rig MakeArcRig(int count, const StandardRigOptions& options = {});

// Where the cameras of a standard rig aim, in the rig frame.
Eigen::Vector3d StandardRigTargetInRig(const Rig& rig, const StandardRigOptions& options = {});

}  // namespace facecap
