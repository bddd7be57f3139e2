#pragma once
// A headless OpenGL context through EGL (Mesa, surfaceless platform), internal to sim.

#include <memory>

namespace g2p::sim {

class EglContext {
 public:
  /// Sets EGL_PLATFORM=surfaceless when unset, initializes the display once per process and
  /// creates an OpenGL context with no surface. Throws g2p::Error with the EGL error on failure.
  static std::unique_ptr<EglContext> Create();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Makes this context current on the calling thread (cheap when it already is).
  void MakeCurrent();

 private:
  EglContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
};

}  // namespace g2p::sim
