// The floor for benchmarks: the least an OSMesa program does to draw the same triangles
// and read colour and depth back. One pass of a pass-through shader (vertex colours, no
// light, texture or instance target), back faces culled, into an RGBA8 + 32-bit float
// depth framebuffer, then one glReadPixels of each; no conversion of either. render_bench measures sim's renderer against it in one
// run, so the ratio does not depend on the machine's load.

#include <stdexcept>
#include <string>
#include <vector>

#include "renderer_gl.h"
#include "scenecheck/sim/renderer.h"

namespace scenecheck::sim {
namespace {

constexpr const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 colour;
uniform mat4 clip_from_object;
out vec4 v_colour;
void main() {
  gl_Position = clip_from_object * vec4(position, 1.0);
  v_colour = colour;
}
)";

constexpr const char* kFragment = R"(#version 330 core
in vec4 v_colour;
out vec4 colour;
void main() { colour = v_colour; }
)";

struct Mesh {
  GLuint vao = 0, vertices = 0, indices = 0;
  GLsizei index_count = 0;
};

class FloorRenderer final : public Renderer {
 public:
  FloorRenderer() {
    program_ = glCreateProgram();
    glAttachShader(program_, gl::CompileShader(GL_VERTEX_SHADER, kVertex));
    glAttachShader(program_, gl::CompileShader(GL_FRAGMENT_SHADER, kFragment));
    glLinkProgram(program_);
    clip_from_object_ = glGetUniformLocation(program_, "clip_from_object");
    glEnable(GL_DEPTH_TEST);
    glFrontFace(GL_CW);  // the projection flips window y, as sim's renderer's
    glEnable(GL_CULL_FACE);
    glGenFramebuffers(1, &framebuffer_);
    glGenRenderbuffers(2, renderbuffers_);
  }

  int AddMesh(const TriangleMesh& mesh) override {
    mesh.Validate();
    context_.MakeCurrent();
    struct Vertex {
      float position[3];
      std::uint8_t colour[4];
    };
    std::vector<Vertex> vertices(mesh.positions.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        vertices[i].position[k] = mesh.positions[i][k];
        vertices[i].colour[k] = mesh.colours[i][k];
      }
      vertices[i].colour[3] = 255;
    }
    Mesh m;
    m.index_count = static_cast<GLsizei>(3 * mesh.triangles.size());
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.vertices);
    glBindBuffer(GL_ARRAY_BUFFER, m.vertices);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(Vertex)),
                 vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &m.indices);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.indices);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(mesh.triangles.size() * sizeof(mesh.triangles[0])),
                 mesh.triangles.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Vertex),
                          reinterpret_cast<const void*>(offsetof(Vertex, colour)));
    glBindVertexArray(0);
    meshes_.push_back(m);
    return static_cast<int>(meshes_.size()) - 1;
  }

  int AddTexture(const Texture&) override { return 0; }  // the floor draws no texture
  void ReleaseTexture(int) override {}

  void Render(const std::vector<RenderItem>& items, const perception::CameraIntrinsics& K,
              const Eigen::Isometry3d& X_WC, const Light&, RenderOutput* out) override {
    context_.MakeCurrent();
    const int w = K.width(), h = K.height();
    out->bgr.create(h, w, CV_8UC4);  // RGBA, rows bottom-up
    out->depth.create(h, w, CV_32FC1);
    if (w != width_ || h != height_) {
      glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
      glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[0]);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                renderbuffers_[0]);
      glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[1]);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                                renderbuffers_[1]);
      width_ = w;
      height_ = h;
    }
    glViewport(0, 0, w, h);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(program_);
    // The same projection as sim's renderer, so that the same pixels are covered.
    const OsMesaParams defaults;
    const Eigen::Matrix4d P = gl::GlProjection(K, defaults.near_m, defaults.far_m);
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    for (const RenderItem& item : items) {
      const Mesh& m = meshes_.at(static_cast<std::size_t>(item.mesh));
      const Eigen::Matrix4f M =
          (P * (X_CW * item.X_WO).matrix() * Eigen::Affine3d(item.scale.asDiagonal()).matrix())
              .cast<float>();
      glUniformMatrix4fv(clip_from_object_, 1, GL_FALSE, M.data());
      glBindVertexArray(m.vao);
      glDrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, out->bgr.data);
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, out->depth.data);
  }

 private:
  gl::OsMesaContext context_;  // first: current before any GL call below
  GLuint program_ = 0;
  GLint clip_from_object_ = -1;
  GLuint framebuffer_ = 0;
  GLuint renderbuffers_[2] = {0, 0};
  int width_ = 0, height_ = 0;
  std::vector<Mesh> meshes_;
};

}  // namespace

std::unique_ptr<Renderer> MakeFloorRenderer() { return std::make_unique<FloorRenderer>(); }

}  // namespace scenecheck::sim
