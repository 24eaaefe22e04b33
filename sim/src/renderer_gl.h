#pragma once
// What the OSMesa renderers share (sim's renderer and the benchmarks' floor): the GL 3.3
// core context, shader compilation and the projection from pinhole intrinsics. Included
// by the renderer translation units alone (GL stays there).

#include <cstdint>
#include <stdexcept>
#include <string>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
// osmesa.h brings in GL/gl.h; libOSMesa exports the GL 3.3 entry points themselves.
#include <GL/glext.h>

#include <Eigen/Core>

#include "scenecheck/perception/camera.h"

namespace scenecheck::sim::gl {

// The OSMesa context and the (tiny) default buffer it must be bound with; all real
// drawing goes to framebuffer objects. One owner, released on destruction.
class OsMesaContext {
 public:
  OsMesaContext() {
    const int core[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS,
                        0, OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                        OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    context_ = OSMesaCreateContextAttribs(core, nullptr);
    if (context_ == nullptr) {
      throw std::runtime_error("OSMesa renderer: cannot create a GL 3.3 core context");
    }
    try {
      MakeCurrent();
    } catch (...) {
      OSMesaDestroyContext(context_);
      throw;
    }
  }
  ~OsMesaContext() {
    // Unbind first: the thread must not keep a dangling current context.
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
  }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  /// Binds the context to the calling thread (cheap when it already is).
  void MakeCurrent() {
    if (OSMesaGetCurrentContext() == context_) return;
    if (!OSMesaMakeCurrent(context_, buffer_, GL_UNSIGNED_BYTE, 1, 1)) {
      throw std::runtime_error("OSMesa renderer: cannot make the context current");
    }
  }

 private:
  OSMesaContext context_ = nullptr;
  std::uint8_t buffer_[4] = {0, 0, 0, 0};
};

/// A compiled shader; throws std::runtime_error with the compiler's log.
inline GLuint CompileShader(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(std::string("OSMesa renderer: shader does not compile: ") + log);
  }
  return shader;
}

/// The projection of a pinhole camera (pixel centres at integers) to GL clip space, with
/// window y flipped so that rows come back top-down: the usual GL frustum applied to the
/// GL camera frame (C rotated by diag(1, -1, -1)), then a flip of window y. clip w = z_C,
/// and window depth d runs from 0 at near to 1 at far: z_C = f n / (f - d (f - n)).
inline Eigen::Matrix4d GlProjection(const perception::CameraIntrinsics& K, double near_m,
                                    double far_m) {
  const double w = K.width(), h = K.height(), n = near_m, f = far_m;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * K.fx() / w;
  P(0, 2) = 2.0 * (K.cx() + 0.5) / w - 1.0;
  P(1, 1) = 2.0 * K.fy() / h;
  P(1, 2) = 2.0 * (K.cy() + 0.5) / h - 1.0;
  P(2, 2) = (f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = 1.0;
  return P;
}

}  // namespace scenecheck::sim::gl
