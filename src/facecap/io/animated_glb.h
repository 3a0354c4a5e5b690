#pragma once

// face.glb: the face mesh animated over a take, as binary glTF 2.0 (Khronos), which Blender,
// three.js and most 3-D tools play. The expression is a set of morph targets, one per muscle
// (the displacement of every vertex at unit contraction in the linear model, NOTES.md 5.1), with
// the contractions as animated weights; the head's rigid motion is the animated transform of the
// face node. glTF is in metres with y up: facecap's millimetres are scaled, and a root node turns
// the rig frame (OpenCV axes, y down, z forward) into glTF's.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "facecap/geometry/rigid3.h"

namespace facecap {

struct MorphTarget {
  std::string name;
  // Displacement of every vertex at weight 1, face frame, mm.
  std::vector<Eigen::Vector3d> position_deltas_mm;
};

struct AnimatedMesh {
  // Neutral mesh in the face frame, mm; normals unit length.
  std::vector<Eigen::Vector3d> positions_mm;
  std::vector<Eigen::Vector3d> normals;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<MorphTarget> targets;

  double frame_rate_hz = 30;
  // weights[frame][target]: one row per animation frame, as long as targets.
  std::vector<std::vector<double>> weights;
  // rig_from_face per frame; empty for a face that stays at the origin.
  std::vector<Rigid3> rig_from_face;

  // Throws facecap::Error (kBadInput) naming `source` when sizes disagree, an index is out of
  // range or a number is not finite.
  void Check(const std::string& source) const;
};

// Writes a .glb atomically.
void WriteAnimatedGlb(const AnimatedMesh& mesh, const std::filesystem::path& path);

}  // namespace facecap
