#pragma once

// A headless OpenGL ES 3 context on Mesa through EGL's surfaceless platform: no display, no
// window, rendering into framebuffer objects (llvmpipe on machines without a GPU).

#include <memory>

namespace facecap {

class HeadlessGl {
 public:
  // Makes the context current on the calling thread; throws facecap::Error (kFailure) saying
  // which EGL step failed when no headless OpenGL ES 3 is available.
  static std::unique_ptr<HeadlessGl> Create();
  ~HeadlessGl();
  HeadlessGl(const HeadlessGl&) = delete;
  HeadlessGl& operator=(const HeadlessGl&) = delete;

 private:
  HeadlessGl() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
};

}  // namespace facecap
