// OSMesa (Mesa's llvmpipe, on the CPU) backend of sim::Renderer. The only translation
// unit that sees GL or OSMesa headers.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "renderer_gl.h"

#include <opencv2/imgproc.hpp>

#include "scenecheck/sim/renderer.h"

namespace scenecheck::sim {
namespace {

using gl::CompileShader;
using gl::OsMesaContext;

/// The next mipmap level of a w x h RGB image: each texel the rounded mean of its 2 x 2
/// block (of the 2 x 1, 1 x 2 or one texel left at an odd size's edge).
void HalveRgb(const std::vector<std::uint8_t>& in, int w, int h, std::vector<std::uint8_t>* out) {
  const int w2 = std::max(1, w / 2), h2 = std::max(1, h / 2);
  out->resize(static_cast<std::size_t>(w2) * h2 * 3);
  const auto at = [&](int x, int y, int c) {
    return static_cast<int>(in[(static_cast<std::size_t>(y) * w + x) * 3 + c]);
  };
  for (int y = 0; y < h2; ++y) {
    const int y0 = std::min(2 * y, h - 1), y1 = std::min(2 * y + 1, h - 1);
    for (int x = 0; x < w2; ++x) {
      const int x0 = std::min(2 * x, w - 1), x1 = std::min(2 * x + 1, w - 1);
      for (int c = 0; c < 3; ++c) {
        const int sum = at(x0, y0, c) + at(x1, y0, c) + at(x0, y1, c) + at(x1, y1, c);
        (*out)[(static_cast<std::size_t>(y) * w2 + x) * 3 + c] =
            static_cast<std::uint8_t>((sum + 2) / 4);
      }
    }
  }
}

// One draw call fills colour (attachment 0) and instance id (attachment 1, an integer
// target: no blending, filtering or antialiasing can touch it) together, so the instance
// image is exact and costs no second pass.
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position_O;
layout(location = 1) in vec3 normal_O;
layout(location = 2) in vec3 vertex_colour;
layout(location = 3) in vec2 uv_O;
uniform mat4 clip_from_object;  // projection * X_CO * scale
uniform mat4 world_from_object; // X_WO * scale
uniform mat3 normal_to_world;   // R_WO * scale^-1: normals under a non-uniform scale
uniform bool use_override;
uniform vec3 override_colour;
uniform vec3 towards_light_W;  // unit
uniform float diffuse;
uniform float ambient;
uniform vec3 light_rgb;
out vec3 bgr;         // albedo * shade, for surfaces without a texture
out vec3 shade;       // light colour * (ambient + intensity * lambert)
out vec2 uv;
out vec3 normal_W;
out vec3 position_W;
void main() {
  gl_Position = clip_from_object * vec4(position_O, 1.0);
  // Lambert: albedo * light colour * (ambient + intensity * max(0, n . l)).
  normal_W = normalize(normal_to_world * normal_O);
  float lambert = max(dot(normal_W, towards_light_W), 0.0);
  vec3 albedo = use_override ? override_colour : vertex_colour;
  shade = light_rgb * (ambient + diffuse * lambert);
  bgr = (albedo * light_rgb * (ambient + diffuse * lambert)).bgr;
  uv = uv_O;
  position_W = (world_from_object * vec4(position_O, 1.0)).xyz;
}
)";

// Textured surfaces take their albedo from the texture (v up, image rows top-down);
// glossy ones add a Blinn-Phong highlight of the light's colour. Without either, the
// colour is the vertex shader's, untouched.
constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 bgr;
in vec3 shade;
in vec2 uv;
in vec3 normal_W;
in vec3 position_W;
uniform uint instance;
uniform bool use_texture;
uniform sampler2D albedo_map;
uniform float gloss;
uniform float shininess;
uniform vec3 eye_W;
uniform vec3 towards_light_W;
uniform vec3 light_rgb;
uniform float diffuse;
layout(location = 0) out vec4 out_bgra;
layout(location = 1) out uint out_instance;
void main() {
  vec3 colour = bgr;  // stored as BGR so the readback is a plain copy
  if (use_texture) colour = (texture(albedo_map, vec2(uv.x, 1.0 - uv.y)).rgb * shade).bgr;
  if (gloss > 0.0) {
    vec3 n = normalize(normal_W);
    vec3 v = normalize(eye_W - position_W);
    if (dot(n, v) < 0.0) n = -n;  // two-sided surfaces: the side the camera sees
    float lit = dot(n, towards_light_W);
    if (lit > 0.0) {
      vec3 h = normalize(towards_light_W + v);
      colour += (gloss * diffuse * light_rgb * pow(max(dot(n, h), 0.0), shininess)).bgr;
    }
  }
  out_bgra = vec4(colour, 1.0);
  out_instance = instance;
}
)";

// Surfaces without texture or gloss (most of them): the vertex shader's colour alone.
// The same output as kFragmentShader for them, with one varying to interpolate instead
// of five (llvmpipe's fragment cost is mostly interpolation).
constexpr const char* kPlainFragmentShader = R"(#version 330 core
in vec3 bgr;
uniform uint instance;
layout(location = 0) out vec4 out_bgra;
layout(location = 1) out uint out_instance;
void main() {
  out_bgra = vec4(bgr, 1.0);
  out_instance = instance;
}
)";

// Interleaved vertex as uploaded: 36 bytes.
struct GpuVertex {
  float position[3];
  float normal[3];
  std::uint8_t colour[4];
  float uv[2];
};

struct GpuMesh {
  GLuint vao = 0;
  GLuint vertices = 0;
  GLuint indices = 0;
  GLsizei index_count = 0;
  bool cull_back_faces = false;  // closed and outward-wound: back faces are never seen
  bool has_uvs = false;
  int texture = -1;  // the mesh's own texture (index into the renderer's), -1: none
};

// True when the mesh is a closed surface wound counter-clockwise seen from outside:
// then, from any camera outside it, the nearest surface on every ray is a front face
// and culling back faces changes no pixel (it halves llvmpipe's work on round objects).
// Vertices are welded by position on a 1 um grid, because seams and caps duplicate them;
// every welded edge must then be used exactly once in each direction.
bool IsClosedOutward(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  std::map<std::array<long long, 3>, std::uint32_t> weld;
  std::vector<std::uint32_t> id(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const std::array<long long, 3> key = {std::llround(mesh.positions[i].x() * 1e6),
                                          std::llround(mesh.positions[i].y() * 1e6),
                                          std::llround(mesh.positions[i].z() * 1e6)};
    id[i] = weld.emplace(key, static_cast<std::uint32_t>(weld.size())).first->second;
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  double volume = 0.0;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = id[t[k]], b = id[t[(k + 1) % 3]];
      if (a != b) ++edges[{a, b}];
    }
    volume += mesh.positions[t[0]].cast<double>().dot(
        mesh.positions[t[1]].cast<double>().cross(mesh.positions[t[2]].cast<double>()));
  }
  for (const auto& [edge, count] : edges) {
    if (count != 1) return false;
    const auto twin = edges.find({edge.second, edge.first});
    if (twin == edges.end() || twin->second != 1) return false;
  }
  return volume > 0.0;
}

void CheckGl(const char* what) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) {
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04x", error);
    throw std::runtime_error(std::string("OSMesa renderer: GL error ") + code + " in " + what);
  }
}

class OsMesaRenderer final : public Renderer {
 public:
  explicit OsMesaRenderer(const OsMesaParams& params) : params_(Checked(params)) {
    full_ = BuildProgram(kFragmentShader);
    plain_ = BuildProgram(kPlainFragmentShader);
    glGenFramebuffers(1, &framebuffer_);
    glGenRenderbuffers(3, renderbuffers_);
    glDisable(GL_DITHER);  // exact, repeatable colours
    glDisable(GL_BLEND);
    // The projection flips window y (see Projection), so faces wound counter-clockwise
    // seen from outside arrive clockwise in window coordinates.
    glFrontFace(GL_CW);
    glCullFace(GL_BACK);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    CheckGl("setup");
  }

  ~OsMesaRenderer() override {
    // GL names belong to this context: release them while it is current.
    context_.MakeCurrent();
    for (const GpuMesh& m : meshes_) {
      glDeleteVertexArrays(1, &m.vao);
      glDeleteBuffers(1, &m.vertices);
      glDeleteBuffers(1, &m.indices);
    }
    if (!textures_.empty()) glDeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
    glDeleteRenderbuffers(3, renderbuffers_);
    glDeleteFramebuffers(1, &framebuffer_);
    glDeleteProgram(full_.id);
    glDeleteProgram(plain_.id);
  }

  int AddMesh(const TriangleMesh& mesh) override {
    mesh.Validate();
    context_.MakeCurrent();
    std::vector<GpuVertex> vertices(mesh.positions.size());
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        vertices[i].position[k] = mesh.positions[i][k];
        vertices[i].normal[k] = mesh.normals[i][k];
        vertices[i].colour[k] = mesh.colours[i][k];
      }
      vertices[i].colour[3] = 255;
      vertices[i].uv[0] = mesh.uvs.empty() ? 0.0f : mesh.uvs[i].x();
      vertices[i].uv[1] = mesh.uvs.empty() ? 0.0f : mesh.uvs[i].y();
    }
    GpuMesh gpu;
    gpu.cull_back_faces = IsClosedOutward(mesh);
    gpu.has_uvs = !mesh.uvs.empty();
    if (mesh.texture) gpu.texture = AddTexture(*mesh.texture);
    gpu.index_count = static_cast<GLsizei>(3 * mesh.triangles.size());
    glGenVertexArrays(1, &gpu.vao);
    glBindVertexArray(gpu.vao);
    glGenBuffers(1, &gpu.vertices);
    glBindBuffer(GL_ARRAY_BUFFER, gpu.vertices);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(GpuVertex)),
                 vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &gpu.indices);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.indices);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(mesh.triangles.size() * sizeof(mesh.triangles[0])),
                 mesh.triangles.data(), GL_STATIC_DRAW);
    const auto stride = static_cast<GLsizei>(sizeof(GpuVertex));
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(GpuVertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(GpuVertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                          reinterpret_cast<const void*>(offsetof(GpuVertex, colour)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(offsetof(GpuVertex, uv)));
    glBindVertexArray(0);
    CheckGl("AddMesh");
    meshes_.push_back(gpu);
    return static_cast<int>(meshes_.size()) - 1;
  }

  int AddTexture(const Texture& texture) override {
    if (texture.width <= 0 || texture.height <= 0 ||
        texture.rgb.size() != static_cast<std::size_t>(texture.width) * texture.height * 3) {
      throw std::invalid_argument("AddTexture: a texture needs width x height x 3 bytes");
    }
    context_.MakeCurrent();
    GLuint name = 0;
    glGenTextures(1, &name);
    glBindTexture(GL_TEXTURE_2D, name);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Row 0 of the image goes to t = 0; the shader looks up (u, 1 - v). The mipmaps are
    // made here: glGenerateMipmap runs a blit whose shaders llvmpipe compiles at the
    // first call, 75 ms of every process that draws a texture.
    int w = texture.width, h = texture.height;
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, w, h, 0, GL_RGB, GL_UNSIGNED_BYTE, texture.rgb.data());
    std::vector<std::uint8_t> level = texture.rgb, next;
    for (int l = 1; w > 1 || h > 1; ++l) {
      HalveRgb(level, w, h, &next);
      w = std::max(1, w / 2);
      h = std::max(1, h / 2);
      glTexImage2D(GL_TEXTURE_2D, l, GL_RGB8, w, h, 0, GL_RGB, GL_UNSIGNED_BYTE, next.data());
      level.swap(next);
    }
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    glBindTexture(GL_TEXTURE_2D, 0);
    CheckGl("AddTexture");
    textures_.push_back(name);
    return static_cast<int>(textures_.size()) - 1;
  }

  void ReleaseTexture(int id) override {
    if (id < 0 || id >= static_cast<int>(textures_.size())) {
      throw std::invalid_argument("ReleaseTexture: unknown texture " + std::to_string(id));
    }
    context_.MakeCurrent();
    GLuint& name = textures_[static_cast<std::size_t>(id)];
    if (name != 0) glDeleteTextures(1, &name);
    name = 0;
  }

  void Render(const std::vector<RenderItem>& items, const perception::CameraIntrinsics& K,
              const Eigen::Isometry3d& X_WC, const Light& light, RenderOutput* out) override {
    CheckInputs(items, light, out);
    context_.MakeCurrent();
    const int width = K.width(), height = K.height();
    EnsureFramebuffer(width, height);

    const GLfloat background[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const GLuint no_instance[4] = {0, 0, 0, 0};
    const GLfloat far_depth = 1.0f;
    glClearBufferfv(GL_COLOR, 0, background);
    glClearBufferuiv(GL_COLOR, 1, no_instance);
    glClearBufferfv(GL_DEPTH, 0, &far_depth);

    SetFrameUniforms(plain_, light, X_WC);
    SetFrameUniforms(full_, light, X_WC);
    const Program* in_use = &full_;
    glActiveTexture(GL_TEXTURE0);

    const Eigen::Matrix4d clip_from_C = Projection(K);
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    bool culling = false;
    glDisable(GL_CULL_FACE);
    for (const RenderItem& item : items) {
      const GpuMesh& mesh = meshes_[static_cast<std::size_t>(item.mesh)];
      if (mesh.index_count == 0) continue;
      const Eigen::Matrix4d clip_from_O =
          clip_from_C * (X_CW * item.X_WO).matrix() *
          Eigen::Vector4d(item.scale.x(), item.scale.y(), item.scale.z(), 1.0).asDiagonal();
      const Eigen::Matrix3f normal_to_world =
          (item.X_WO.linear() * item.scale.cwiseInverse().asDiagonal()).cast<float>();
      const Eigen::Matrix4f clip_from_O_f = clip_from_O.cast<float>();
      const Eigen::Matrix4f world_from_O_f =
          (item.X_WO.matrix() *
           Eigen::Vector4d(item.scale.x(), item.scale.y(), item.scale.z(), 1.0).asDiagonal())
              .cast<float>();
      const int texture = item.texture >= 0 ? item.texture : mesh.texture;
      const Program& program = texture >= 0 || item.gloss > 0.0 ? full_ : plain_;
      if (&program != in_use) {
        in_use = &program;
        glUseProgram(program.id);
      }
      const Uniforms& loc = program.loc;
      // Eigen's default storage is column-major, as GL expects.
      glUniformMatrix4fv(loc.clip_from_object, 1, GL_FALSE, clip_from_O_f.data());
      glUniformMatrix4fv(loc.world_from_object, 1, GL_FALSE, world_from_O_f.data());
      glUniform1i(loc.use_texture, texture >= 0 ? 1 : 0);
      if (texture >= 0) glBindTexture(GL_TEXTURE_2D, textures_[static_cast<std::size_t>(texture)]);
      glUniform1f(loc.gloss, static_cast<float>(item.gloss));
      glUniform1f(loc.shininess, static_cast<float>(item.shininess));
      glUniformMatrix3fv(loc.normal_to_world, 1, GL_FALSE, normal_to_world.data());
      glUniform1i(loc.use_override, item.colour.has_value() ? 1 : 0);
      if (item.colour) {
        glUniform3f(loc.override_colour, (*item.colour)[0] / 255.0f,
                    (*item.colour)[1] / 255.0f, (*item.colour)[2] / 255.0f);
      }
      glUniform1ui(loc.instance, item.instance);
      if (mesh.cull_back_faces != culling) {
        culling = mesh.cull_back_faces;
        culling ? glEnable(GL_CULL_FACE) : glDisable(GL_CULL_FACE);
      }
      glBindVertexArray(mesh.vao);
      glDrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glBindVertexArray(0);
    glBindTexture(GL_TEXTURE_2D, 0);

    ReadBack(width, height, out);
    CheckGl("Render");
  }

 private:
  struct Uniforms {
    GLint clip_from_object = -1, normal_to_world = -1, use_override = -1, override_colour = -1;
    GLint towards_light = -1, diffuse = -1, ambient = -1, light_rgb = -1, instance = -1;
    GLint world_from_object = -1, use_texture = -1, albedo_map = -1, gloss = -1, shininess = -1;
    GLint eye = -1;
  };
  struct Program {
    GLuint id = 0;
    Uniforms loc;
  };


  static OsMesaParams Checked(const OsMesaParams& params) {
    if (!(params.near_m > 0.0) || !(params.near_m < params.far_m)) {
      throw std::invalid_argument("OSMesa renderer: need 0 < near_m < far_m, got " +
                                  std::to_string(params.near_m) + ", " +
                                  std::to_string(params.far_m));
    }
    return params;
  }

  Program BuildProgram(const char* fragment_source) {
    const GLuint vs = CompileShader(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = CompileShader(GL_FRAGMENT_SHADER, fragment_source);
    Program p;
    p.id = glCreateProgram();
    glAttachShader(p.id, vs);
    glAttachShader(p.id, fs);
    glLinkProgram(p.id);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = GL_FALSE;
    glGetProgramiv(p.id, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
      char log[2048] = {};
      glGetProgramInfoLog(p.id, sizeof(log), nullptr, log);
      throw std::runtime_error(std::string("OSMesa renderer: shaders do not link: ") + log);
    }
    // A uniform the program does not use has location -1: setting it does nothing.
    Uniforms& loc = p.loc;
    loc.clip_from_object = glGetUniformLocation(p.id, "clip_from_object");
    loc.normal_to_world = glGetUniformLocation(p.id, "normal_to_world");
    loc.use_override = glGetUniformLocation(p.id, "use_override");
    loc.override_colour = glGetUniformLocation(p.id, "override_colour");
    loc.towards_light = glGetUniformLocation(p.id, "towards_light_W");
    loc.diffuse = glGetUniformLocation(p.id, "diffuse");
    loc.ambient = glGetUniformLocation(p.id, "ambient");
    loc.light_rgb = glGetUniformLocation(p.id, "light_rgb");
    loc.instance = glGetUniformLocation(p.id, "instance");
    loc.world_from_object = glGetUniformLocation(p.id, "world_from_object");
    loc.use_texture = glGetUniformLocation(p.id, "use_texture");
    loc.albedo_map = glGetUniformLocation(p.id, "albedo_map");
    loc.gloss = glGetUniformLocation(p.id, "gloss");
    loc.shininess = glGetUniformLocation(p.id, "shininess");
    loc.eye = glGetUniformLocation(p.id, "eye_W");
    return p;
  }

  /// The uniforms of a frame: the light and the eye.
  static void SetFrameUniforms(const Program& p, const Light& light,
                               const Eigen::Isometry3d& X_WC) {
    glUseProgram(p.id);
    const Eigen::Vector3d towards_light_W = light.direction_W.normalized();
    glUniform3f(p.loc.towards_light, static_cast<float>(towards_light_W.x()),
                static_cast<float>(towards_light_W.y()), static_cast<float>(towards_light_W.z()));
    glUniform1f(p.loc.diffuse, static_cast<float>(light.intensity));
    glUniform1f(p.loc.ambient, static_cast<float>(light.ambient));
    glUniform3f(p.loc.light_rgb, static_cast<float>(light.colour_rgb.x()),
                static_cast<float>(light.colour_rgb.y()), static_cast<float>(light.colour_rgb.z()));
    glUniform3f(p.loc.eye, static_cast<float>(X_WC.translation().x()),
                static_cast<float>(X_WC.translation().y()),
                static_cast<float>(X_WC.translation().z()));
    glUniform1i(p.loc.albedo_map, 0);
  }

  void CheckInputs(const std::vector<RenderItem>& items, const Light& light,
                   const RenderOutput* out) const {
    if (out == nullptr) throw std::invalid_argument("Render: output must not be null");
    if (!(light.intensity >= 0.0) || !(light.ambient >= 0.0) ||
        !(light.colour_rgb.minCoeff() >= 0.0) || !(light.direction_W.norm() > 0.0)) {
      throw std::invalid_argument(
          "Render: light needs a non-zero direction and intensity, ambient, colour >= 0");
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (items[i].mesh < 0 || items[i].mesh >= static_cast<int>(meshes_.size())) {
        throw std::invalid_argument("Render: item " + std::to_string(i) + " names mesh " +
                                    std::to_string(items[i].mesh) + ", expected 0.." +
                                    std::to_string(static_cast<int>(meshes_.size()) - 1));
      }
      if (!(items[i].scale.minCoeff() > 0.0)) {
        throw std::invalid_argument("Render: item " + std::to_string(i) +
                                    " needs a positive scale on every axis");
      }
      if (items[i].texture >= static_cast<int>(textures_.size()) ||
          (items[i].texture >= 0 && (textures_[static_cast<std::size_t>(items[i].texture)] == 0 ||
                                     !meshes_[static_cast<std::size_t>(items[i].mesh)].has_uvs))) {
        throw std::invalid_argument("Render: item " + std::to_string(i) + " names texture " +
                                    std::to_string(items[i].texture) +
                                    ", which is unknown or released, or its mesh has no texture coordinates");
      }
      if (!(items[i].gloss >= 0.0 && items[i].gloss <= 1.0) || !(items[i].shininess >= 1.0)) {
        throw std::invalid_argument("Render: item " + std::to_string(i) +
                                    " needs gloss in [0, 1] and shininess >= 1");
      }
    }
  }

  // Pinhole K and the optical frame C (x right, y down, z forward) straight to clip space.
  // Pixel (u, v) has its centre at integer coordinates while GL's window pixel i covers
  // [i, i+1], so window x = u + 0.5 and window y = v + 0.5. Window row 0 is the first row
  // glReadPixels returns, so rows come back top-down: the vertical flip is done here, once,
  // for free. (This equals the usual GL frustum applied to the GL camera frame, which is C
  // rotated by diag(1, -1, -1), followed by a flip of window y.) clip w = z_C, and window
  // depth d runs from 0 at near to 1 at far: z_C = f n / (f - d (f - n)), see ReadBack.
  Eigen::Matrix4d Projection(const perception::CameraIntrinsics& K) const {
    return gl::GlProjection(K, params_.near_m, params_.far_m);
  }

  void EnsureFramebuffer(int width, int height) {
    if (width == fb_width_ && height == fb_height_) return;
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    const GLenum formats[3] = {GL_RGBA8, GL_R16UI, GL_DEPTH_COMPONENT32F};
    const GLenum attachments[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1,
                                   GL_DEPTH_ATTACHMENT};
    for (int i = 0; i < 3; ++i) {
      glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[i]);
      glRenderbufferStorage(GL_RENDERBUFFER, formats[i], width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachments[i], GL_RENDERBUFFER,
                                renderbuffers_[i]);
    }
    const GLenum draw[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, draw);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("OSMesa renderer: incomplete framebuffer for " +
                               std::to_string(width) + "x" + std::to_string(height));
    }
    glViewport(0, 0, width, height);
    CheckGl("framebuffer");
    fb_width_ = width;
    fb_height_ = height;
  }

  // Reads the three attachments straight into out's (reused) images; see Projection for
  // why no row flip is needed.
  void ReadBack(int width, int height, RenderOutput* out) {
    out->bgr.create(height, width, CV_8UC3);
    out->depth.create(height, width, CV_32FC1);
    out->instance.create(height, width, CV_16UC1);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    auto read = [&](cv::Mat& image, GLenum buffer, GLenum format, GLenum type) {
      glPixelStorei(GL_PACK_ROW_LENGTH, static_cast<GLint>(image.step1() / image.channels()));
      if (buffer != GL_NONE) glReadBuffer(buffer);
      glReadPixels(0, 0, width, height, format, type, image.data);
    };
    // The shader stored B, G, R in the R, G, B channels. Read as the attachment's own
    // RGBA (Mesa's copy; RGB takes its per-pixel conversion path, 3x slower), then the
    // alpha dropped.
    rgba_.create(height, width, CV_8UC4);
    read(rgba_, GL_COLOR_ATTACHMENT0, GL_RGBA, GL_UNSIGNED_BYTE);
    cv::cvtColor(rgba_, out->bgr, cv::COLOR_RGBA2RGB);
    read(out->instance, GL_COLOR_ATTACHMENT1, GL_RED_INTEGER, GL_UNSIGNED_SHORT);
    read(out->depth, GL_NONE, GL_DEPTH_COMPONENT, GL_FLOAT);
    glPixelStorei(GL_PACK_ROW_LENGTH, 0);

    // Window depth to metres along the optical axis; the cleared value 1 means no hit.
    const float n = static_cast<float>(params_.near_m), f = static_cast<float>(params_.far_m);
    const float fn = f * n, f_minus_n = f - n;
    // Branch-free, so that the row vectorises: the divisor is at least n for d <= 1.
    for (int v = 0; v < height; ++v) {
      float* __restrict row = out->depth.ptr<float>(v);
      for (int u = 0; u < width; ++u) {
        const float d = row[u];
        const float z = fn / (f - d * f_minus_n);
        row[u] = d < 1.0f ? z : 0.0f;
      }
    }
  }

  OsMesaParams params_;
  OsMesaContext context_;  // declared first among GL owners: destroyed after them
  cv::Mat rgba_;   // the colour attachment as read back
  Program full_;   // textures and gloss
  Program plain_;  // neither
  GLuint framebuffer_ = 0;
  GLuint renderbuffers_[3] = {0, 0, 0};  // colour, instance, depth
  int fb_width_ = 0, fb_height_ = 0;
  std::vector<GpuMesh> meshes_;
  std::vector<GLuint> textures_;
};

}  // namespace

std::unique_ptr<Renderer> MakeOsMesaRenderer(const OsMesaParams& params) {
  return std::make_unique<OsMesaRenderer>(params);
}

}  // namespace scenecheck::sim
