#pragma once
// Off-screen RGB-D rendering behind a small interface, so that another backend
// (EGL surfaceless, say, once Mesa drops OSMesa) can replace OSMesa without touching
// callers.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "scenecheck/perception/camera.h"
#include "scenecheck/sim/mesh.h"

namespace scenecheck::sim {

/// A directional light plus ambient term (Lambert shading).
struct Light {
  Eigen::Vector3d direction_W{0.3, 0.2, 1.0};   ///< towards the light, need not be unit
  double intensity = 0.8;                        ///< diffuse scale, >= 0
  double ambient = 0.35;                         ///< ambient scale, >= 0
  Eigen::Vector3d colour_rgb{1.0, 1.0, 1.0};     ///< per-channel factors (colour temperature)
};

/// One mesh instance to draw.
struct RenderItem {
  int mesh = -1;                                  ///< id returned by Renderer::AddMesh
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones(); ///< per-axis scale in O
  std::optional<Rgb> colour;                      ///< overrides the mesh's vertex colours
  std::uint16_t instance = 0;                     ///< written to the instance image; 0 = none
  /// A texture of Renderer::AddTexture that replaces the mesh's own (or its colours); the
  /// mesh must have texture coordinates. -1: the mesh's own texture, if any.
  int texture = -1;
  /// Specular reflectance in [0, 1] (0: matte) and the highlight's Blinn-Phong exponent.
  double gloss = 0.0;
  double shininess = 40.0;
};

/// The images of one render, all K.width() x K.height(), rows top-down.
/// bgr: CV_8UC3; depth: CV_32FC1 metres along the optical axis, 0 where nothing was hit;
/// instance: CV_16UC1, RenderItem::instance of the visible surface, 0 where nothing was hit.
struct RenderOutput {
  cv::Mat bgr;
  cv::Mat depth;
  cv::Mat instance;
};

/// Renders meshes from a pinhole camera. Not thread-safe; one per thread.
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Uploads a mesh once; returns its id for RenderItem::mesh. A closed mesh wound
  /// counter-clockwise seen from outside may be drawn with back faces culled (invisible
  /// from inside it); any other mesh is drawn two-sided. Throws std::invalid_argument
  /// for an invalid mesh (TriangleMesh::Validate).
  virtual int AddMesh(const TriangleMesh& mesh) = 0;
  /// Uploads a texture once (mipmapped, repeating); returns its id for
  /// RenderItem::texture. A mesh's own texture is uploaded by AddMesh.
  virtual int AddTexture(const Texture& texture) = 0;
  /// Frees a texture of AddTexture; its id must not be drawn with again. Throws
  /// std::invalid_argument for an id never given out.
  virtual void ReleaseTexture(int id) = 0;
  /// Draws items seen from X_WC (optical frame: x right, y down, z forward) with
  /// intrinsics K. Reuses out's buffers when their size and type already fit.
  /// Colour = albedo (the texture, else RenderItem::colour, else the vertex colour) *
  /// Light::colour_rgb * (ambient + intensity * max(0, n . l)), plus for glossy items
  /// gloss * intensity * Light::colour_rgb * max(0, n . h)^shininess (Blinn-Phong, h the
  /// half vector of light and view), background black. Depth is geometric (the
  /// sensor's range and noise are the camera model's business). Throws
  /// std::invalid_argument for an unknown mesh id, a non-positive scale or a bad light.
  virtual void Render(const std::vector<RenderItem>& items,
                      const perception::CameraIntrinsics& K, const Eigen::Isometry3d& X_WC,
                      const Light& light, RenderOutput* out) = 0;
};

/// Parameters of the OSMesa (llvmpipe, CPU) backend.
struct OsMesaParams {
  double near_m = 0.05;  ///< clipping planes of the projection; depth is exact between them
  double far_m = 30.0;
};

/// Creates the OSMesa backend. Throws std::runtime_error when no context can be made.
std::unique_ptr<Renderer> MakeOsMesaRenderer(const OsMesaParams& params = {});

/// For benchmarks only: the floor of any OSMesa renderer of these scenes. It draws the
/// meshes' vertex colours with a pass-through shader, back faces culled, and reads colour
/// (bgr holds RGBA, rows bottom-up) and the raw depth buffer (window depth, not metres)
/// back; no light, textures, instance image or conversion. render_bench compares the renderer
/// above with it.
std::unique_ptr<Renderer> MakeFloorRenderer();

}  // namespace scenecheck::sim
