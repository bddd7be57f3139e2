#include "egl_context.h"

#include <EGL/egl.h>

#include <cstdlib>
#include <mutex>

#include "g2p/core/error.h"

namespace g2p::sim {

namespace {

EGLDisplay SharedDisplay() {
  static std::once_flag once;
  static EGLDisplay display = EGL_NO_DISPLAY;
  static std::string error;
  std::call_once(once, [] {
    // Mesa picks its platform from the environment; surfaceless needs no X or Wayland
    setenv("EGL_PLATFORM", "surfaceless", 0);
    EGLDisplay d = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (d == EGL_NO_DISPLAY) {
      error = "eglGetDisplay returned no display";
      return;
    }
    EGLint major = 0, minor = 0;
    if (eglInitialize(d, &major, &minor) != EGL_TRUE) {
      error = fmt::format("eglInitialize failed (EGL error 0x{:x})", eglGetError());
      return;
    }
    display = d;
  });
  if (display == EGL_NO_DISPLAY)
    Fail("headless rendering unavailable: {} (install libegl-mesa0 libgl1-mesa-dri, or set "
         "sim.camera.enabled=false)", error);
  return display;
}

}  // namespace

std::unique_ptr<EglContext> EglContext::Create() {
  EGLDisplay display = SharedDisplay();
  const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                            EGL_RED_SIZE,     8,               EGL_GREEN_SIZE,      8,
                            EGL_BLUE_SIZE,    8,               EGL_ALPHA_SIZE,      8,
                            EGL_DEPTH_SIZE,   24,              EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (eglChooseConfig(display, attribs, &config, 1, &count) != EGL_TRUE || count < 1)
    Fail("eglChooseConfig found no pbuffer + OpenGL config (EGL error 0x{:x})", eglGetError());
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE)
    Fail("eglBindAPI(EGL_OPENGL_API) failed (EGL error 0x{:x})", eglGetError());
  EGLContext ctx = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (ctx == EGL_NO_CONTEXT)
    Fail("eglCreateContext failed (EGL error 0x{:x})", eglGetError());
  std::unique_ptr<EglContext> out(new EglContext());
  out->display_ = display;
  out->context_ = ctx;
  out->MakeCurrent();
  return out;
}

void EglContext::MakeCurrent() {
  if (eglGetCurrentContext() == context_) return;
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE)
    Fail("eglMakeCurrent failed (EGL error 0x{:x})", eglGetError());
}

EglContext::~EglContext() {
  if (eglGetCurrentContext() == context_)
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
}

}  // namespace g2p::sim
