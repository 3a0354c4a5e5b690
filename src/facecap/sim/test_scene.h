#pragma once

// Simple meshes for the rasteriser's tests and benchmark and for scene props (occluders, teeth):
// finely tessellated, with outward normals; and the small camera of the rasteriser's tests.

#include <Eigen/Core>

#include "facecap/camera/camera.h"
#include "facecap/sim/rasterizer.h"

namespace facecap {

// A sphere of `radius_mm` around `centre_in_rig`, `rings` latitude bands.
RenderMesh MakeSphereMesh(const Eigen::Vector3f& centre_in_rig, float radius_mm, int rings,
                          float albedo);

// A flat rectangle: centre, two half-extent axes (mm, in the rig frame), `cells` x `cells` quads;
// the normal is axis_u x axis_v.
RenderMesh MakeRectangleMesh(const Eigen::Vector3f& centre_in_rig, const Eigen::Vector3f& axis_u,
                             const Eigen::Vector3f& axis_v, int cells, float albedo);

// 320 x 240, f = 600 px, at the rig's origin looking along +z; radial distortion k1 (and k2 =
// 0.05 with it) when k1 is not 0.
Camera MakeTestCamera(double k1 = 0);

}  // namespace facecap
