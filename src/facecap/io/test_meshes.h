#pragma once

// Small meshes for the io tests.

#include "facecap/io/animated_glb.h"

namespace facecap::testing {

// A 20 mm cube with one morph target that lifts the top and one that widens it, animated over
// `frames` frames while it turns about y and slides along x, 800 mm in front of the rig.
inline AnimatedMesh SmallAnimatedCube(int frames = 12) {
  AnimatedMesh mesh;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1) ? 10 : -10, (i & 2) ? 10 : -10, (i & 4) ? 10 : -10);
    mesh.positions_mm.push_back(corner);
    mesh.normals.push_back(corner.normalized());
  }
  mesh.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  MorphTarget lift{"lift", std::vector<Eigen::Vector3d>(8, Eigen::Vector3d::Zero())};
  MorphTarget widen{"widen", std::vector<Eigen::Vector3d>(8, Eigen::Vector3d::Zero())};
  for (int i = 0; i < 8; ++i) {
    if (i & 2) lift.position_deltas_mm[i] = Eigen::Vector3d(0, 5, 0);
    widen.position_deltas_mm[i] = Eigen::Vector3d(mesh.positions_mm[i].x() * 0.2, 0, 0);
  }
  mesh.targets = {lift, widen};
  for (int f = 0; f < frames; ++f) {
    const double s = f / (frames - 1.0);
    mesh.weights.push_back({s, -0.25 + 1.1 * s});
    mesh.rig_from_face.push_back(Rigid3::FromRotationVector(Eigen::Vector3d(0, 0.6 * s, 0),
                                                            Eigen::Vector3d(11 * s, 0, 800)));
  }
  return mesh;
}

}  // namespace facecap::testing
