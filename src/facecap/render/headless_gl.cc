#include "facecap/render/headless_gl.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <string>

#include "facecap/util/error.h"

namespace facecap {
namespace {

[[noreturn]] void Fail(const std::string& step) {
  char code[16];
  std::snprintf(code, sizeof(code), "0x%04x", eglGetError());
  throw Failure("headless OpenGL", step + " failed (EGL error " + code + ")",
                "install Mesa's EGL and DRI drivers: libegl-mesa0 libgl1-mesa-dri");
}

}  // namespace

std::unique_ptr<HeadlessGl> HeadlessGl::Create() {
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) Fail("eglGetPlatformDisplayEXT lookup");
  EGLDisplay display =
      get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) Fail("opening the surfaceless display");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) Fail("eglInitialize");
  if (!eglBindAPI(EGL_OPENGL_ES_API)) Fail("eglBindAPI(OpenGL ES)");
  const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint config_count = 0;
  eglChooseConfig(display, config_attributes, &config, 1, &config_count);
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_NONE};
  EGLContext context = eglCreateContext(display, config_count > 0 ? config : EGL_NO_CONFIG_KHR,
                                        EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT) Fail("creating an OpenGL ES 3 context");
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) Fail("eglMakeCurrent");
  std::unique_ptr<HeadlessGl> gl(new HeadlessGl());
  gl->display_ = display;
  gl->context_ = context;
  return gl;
}

HeadlessGl::~HeadlessGl() {
  if (display_ == nullptr) return;
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
  eglTerminate(display_);
}

}  // namespace facecap
