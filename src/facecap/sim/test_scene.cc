#include "facecap/sim/test_scene.h"

#include <cmath>
#include <numbers>

namespace facecap {

RenderMesh MakeSphereMesh(const Eigen::Vector3f& centre_in_rig, float radius_mm, int rings,
                          float albedo) {
  RenderMesh mesh;
  const int segments = 2 * rings;
  for (int i = 0; i <= rings; ++i) {
    const double polar = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double azimuth = 2 * std::numbers::pi * j / segments;
      const Eigen::Vector3f normal(static_cast<float>(std::sin(polar) * std::cos(azimuth)),
                                   static_cast<float>(std::cos(polar)),
                                   static_cast<float>(std::sin(polar) * std::sin(azimuth)));
      mesh.positions_in_rig.push_back(centre_in_rig + radius_mm * normal);
      mesh.normals_in_rig.push_back(normal);
      mesh.albedo.push_back(albedo);
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j, b = i * segments + (j + 1) % segments;
      const int c = a + segments, d = b + segments;
      if (i > 0) mesh.triangles.emplace_back(a, b, c);
      if (i < rings - 1) mesh.triangles.emplace_back(b, d, c);
    }
  }
  return mesh;
}

RenderMesh MakeRectangleMesh(const Eigen::Vector3f& centre_in_rig, const Eigen::Vector3f& axis_u,
                             const Eigen::Vector3f& axis_v, int cells, float albedo) {
  RenderMesh mesh;
  const Eigen::Vector3f normal = axis_u.cross(axis_v).normalized();
  for (int i = 0; i <= cells; ++i) {
    for (int j = 0; j <= cells; ++j) {
      const float u = 2.0f * j / cells - 1, v = 2.0f * i / cells - 1;
      mesh.positions_in_rig.push_back(centre_in_rig + u * axis_u + v * axis_v);
      mesh.normals_in_rig.push_back(normal);
      mesh.albedo.push_back(albedo);
    }
  }
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      const int a = i * (cells + 1) + j, b = a + 1, c = a + cells + 1, d = c + 1;
      mesh.triangles.emplace_back(a, b, d);
      mesh.triangles.emplace_back(a, d, c);
    }
  }
  return mesh;
}

Camera MakeTestCamera(double k1) {
  Camera camera;
  camera.name = "test";
  camera.image_width = 320;
  camera.image_height = 240;
  camera.fx = camera.fy = 600;
  camera.cx = 159.5;
  camera.cy = 119.5;
  camera.distortion.k1 = k1;
  camera.distortion.k2 = k1 == 0 ? 0 : 0.05;
  return camera;
}

}  // namespace facecap
