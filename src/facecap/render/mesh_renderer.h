#pragma once

// Renders a triangle mesh as a camera of the rig sees it, headless (headless_gl.h), for
// face.mp4: the re-animated face beside camera 0's image. The camera is a pinhole with K and
// cam_from_rig; lens distortion is left out, since the render is for looking, not measuring.

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "facecap/camera/camera.h"

namespace facecap {

class HeadlessGl;

struct MeshRenderOptions {
  cv::Scalar background_bgr = cv::Scalar(40, 33, 29);
  Eigen::Vector3f skin_rgb = Eigen::Vector3f(0.86f, 0.70f, 0.60f);
  float ambient = 0.25f;
  double near_mm = 50;
  double far_mm = 5000;
};

class MeshRenderer {
 public:
  // An image of camera.image_width x camera.image_height; throws facecap::Error (kFailure)
  // when no headless OpenGL is available.
  MeshRenderer(const Camera& camera, const MeshRenderOptions& options = {});
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  // The triangles stay the same over a take; positions and normals change every frame.
  void SetTriangles(const std::vector<Eigen::Vector3i>& triangles);
  // Positions and normals in the rig frame (mm); returns an 8-bit BGR image. Lit by a light at
  // the camera (Lambert, two-sided) plus ambient light.
  cv::Mat Render(const std::vector<Eigen::Vector3d>& positions_in_rig,
                 const std::vector<Eigen::Vector3d>& normals_in_rig);

 private:
  Camera camera_;
  MeshRenderOptions options_;
  std::unique_ptr<HeadlessGl> gl_;
  unsigned program_ = 0, framebuffer_ = 0, color_ = 0, depth_ = 0;
  unsigned vertex_array_ = 0, position_buffer_ = 0, normal_buffer_ = 0, index_buffer_ = 0;
  int index_count_ = 0;
  std::vector<float> staging_;
};

}  // namespace facecap
