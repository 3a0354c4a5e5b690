#include "facecap/render/mesh_renderer.h"

#include <GLES3/gl3.h>

#include <opencv2/imgproc.hpp>
#include <string>

#include "facecap/render/headless_gl.h"
#include "facecap/util/error.h"

namespace facecap {
namespace {

// The vertex shader projects like Camera::ProjectFromCam without distortion: u = fx x/z + cx.
// Pixel centres are at integer coordinates, so pixel u spans [u - 0.5, u + 0.5] and the image
// [-0.5, W - 0.5]. Writing clip = (ndc * z, z) keeps interpolation perspective-correct.
constexpr const char* kVertexShader = R"(#version 300 es
uniform mat3 cam_from_rig_rotation;
uniform vec3 cam_from_rig_translation;
uniform vec4 intrinsics;  // fx fy cx cy
uniform vec2 image_size;
uniform vec2 depth_range;
layout(location = 0) in vec3 position_in_rig;
layout(location = 1) in vec3 normal_in_rig;
out vec3 normal_in_cam;
out vec3 point_in_cam;
void main() {
  point_in_cam = cam_from_rig_rotation * position_in_rig + cam_from_rig_translation;
  normal_in_cam = cam_from_rig_rotation * normal_in_rig;
  float z = point_in_cam.z;
  float u = intrinsics.x * point_in_cam.x / z + intrinsics.z;
  float v = intrinsics.y * point_in_cam.y / z + intrinsics.w;
  float ndc_x = (u + 0.5) / image_size.x * 2.0 - 1.0;
  float ndc_y = 1.0 - (v + 0.5) / image_size.y * 2.0;
  float ndc_z = (z - depth_range.x) / (depth_range.y - depth_range.x) * 2.0 - 1.0;
  gl_Position = vec4(ndc_x * z, ndc_y * z, ndc_z * z, z);
}
)";

constexpr const char* kFragmentShader = R"(#version 300 es
precision highp float;
uniform vec3 skin;
uniform float ambient;
in vec3 normal_in_cam;
in vec3 point_in_cam;
out vec4 color;
void main() {
  vec3 to_light = normalize(-point_in_cam);
  float lambert = abs(dot(normalize(normal_in_cam), to_light));
  color = vec4(skin * (ambient + (1.0 - ambient) * lambert), 1.0);
}
)";

unsigned CompileShader(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    throw Failure("mesh renderer", std::string("shader does not compile: ") + log);
  }
  return shader;
}

}  // namespace

MeshRenderer::MeshRenderer(const Camera& camera, const MeshRenderOptions& options)
    : camera_(camera), options_(options), gl_(HeadlessGl::Create()) {
  const GLuint vertex = CompileShader(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fragment = CompileShader(GL_FRAGMENT_SHADER, kFragmentShader);
  program_ = glCreateProgram();
  glAttachShader(program_, vertex);
  glAttachShader(program_, fragment);
  glLinkProgram(program_);
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  GLint linked = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &linked);
  if (!linked) throw Failure("mesh renderer", "shader program does not link");

  glGenRenderbuffers(1, &color_);
  glBindRenderbuffer(GL_RENDERBUFFER, color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, camera.image_width, camera.image_height);
  glGenRenderbuffers(1, &depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, camera.image_width,
                        camera.image_height);
  glGenFramebuffers(1, &framebuffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw Failure("mesh renderer", "the framebuffer is incomplete");
  }
  glGenVertexArrays(1, &vertex_array_);
  glBindVertexArray(vertex_array_);
  glGenBuffers(1, &position_buffer_);
  glGenBuffers(1, &normal_buffer_);
  glGenBuffers(1, &index_buffer_);
  glBindBuffer(GL_ARRAY_BUFFER, position_buffer_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, normal_buffer_);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_buffer_);
}

MeshRenderer::~MeshRenderer() {
  glDeleteBuffers(1, &position_buffer_);
  glDeleteBuffers(1, &normal_buffer_);
  glDeleteBuffers(1, &index_buffer_);
  glDeleteVertexArrays(1, &vertex_array_);
  glDeleteFramebuffers(1, &framebuffer_);
  glDeleteRenderbuffers(1, &color_);
  glDeleteRenderbuffers(1, &depth_);
  glDeleteProgram(program_);
}

void MeshRenderer::SetTriangles(const std::vector<Eigen::Vector3i>& triangles) {
  std::vector<GLuint> indices;
  indices.reserve(3 * triangles.size());
  for (const Eigen::Vector3i& triangle : triangles) {
    for (int k = 0; k < 3; ++k) indices.push_back(static_cast<GLuint>(triangle[k]));
  }
  glBindVertexArray(vertex_array_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, indices.size() * sizeof(GLuint), indices.data(),
               GL_STATIC_DRAW);
  index_count_ = static_cast<int>(indices.size());
}

cv::Mat MeshRenderer::Render(const std::vector<Eigen::Vector3d>& positions_in_rig,
                             const std::vector<Eigen::Vector3d>& normals_in_rig) {
  auto upload = [this](GLuint buffer, const std::vector<Eigen::Vector3d>& vectors) {
    staging_.resize(3 * vectors.size());
    for (size_t i = 0; i < vectors.size(); ++i) {
      for (int k = 0; k < 3; ++k) staging_[3 * i + k] = static_cast<float>(vectors[i][k]);
    }
    glBindBuffer(GL_ARRAY_BUFFER, buffer);
    glBufferData(GL_ARRAY_BUFFER, staging_.size() * sizeof(float), staging_.data(), GL_STREAM_DRAW);
  };
  glBindVertexArray(vertex_array_);
  upload(position_buffer_, positions_in_rig);
  upload(normal_buffer_, normals_in_rig);

  const int width = camera_.image_width;
  const int height = camera_.image_height;
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glViewport(0, 0, width, height);
  glEnable(GL_DEPTH_TEST);
  glClearColor(options_.background_bgr[2] / 255.0f, options_.background_bgr[1] / 255.0f,
               options_.background_bgr[0] / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(program_);
  const Eigen::Matrix3f rotation = camera_.cam_from_rig.rotation.cast<float>();
  const Eigen::Vector3f translation = camera_.cam_from_rig.translation.cast<float>();
  // Eigen is column-major, as GL expects without transposition.
  glUniformMatrix3fv(glGetUniformLocation(program_, "cam_from_rig_rotation"), 1, GL_FALSE,
                     rotation.data());
  glUniform3fv(glGetUniformLocation(program_, "cam_from_rig_translation"), 1, translation.data());
  glUniform4f(glGetUniformLocation(program_, "intrinsics"), camera_.fx, camera_.fy, camera_.cx,
              camera_.cy);
  glUniform2f(glGetUniformLocation(program_, "image_size"), width, height);
  glUniform2f(glGetUniformLocation(program_, "depth_range"), options_.near_mm, options_.far_mm);
  glUniform3fv(glGetUniformLocation(program_, "skin"), 1, options_.skin_rgb.data());
  glUniform1f(glGetUniformLocation(program_, "ambient"), options_.ambient);
  glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);

  cv::Mat rgba(height, width, CV_8UC4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);  // GL's first row is the bottom of the image.
  return bgr;
}

}  // namespace facecap
