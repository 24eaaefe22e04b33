#pragma once
// Triangle meshes: the value type shared by physics (convex hulls), rendering and the
// catalog, loading through assimp, writing PLY, and the shapes the catalog is made of.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace scenecheck::sim {

using Rgb = std::array<std::uint8_t, 3>;

/// An RGB image a surface is painted with: rows top-down, 3 bytes a pixel. Made once
/// (MakeTexture, LoadTexture, sim/texture.h) and shared: its hash names its content, so
/// a renderer uploads each distinct texture once.
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3
  std::string path;               ///< the file it was read from; empty when made
  std::uint64_t hash = 0;         ///< of width, height and rgb

  Rgb At(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

/// A texture of the given pixels. Throws std::invalid_argument unless width, height > 0
/// and rgb holds width * height * 3 bytes.
std::shared_ptr<const Texture> MakeTexture(int width, int height, std::vector<std::uint8_t> rgb,
                                           std::string path = "");

/// Reads a PNG or JPEG (any image OpenCV reads) as a texture. Throws std::runtime_error
/// "<path>: cannot read texture: <why>" when the file is missing or not an image.
std::shared_ptr<const Texture> LoadTexture(const std::string& path);

/// An indexed triangle mesh in metres, in the object frame O (z up, origin at the
/// centre of the bottom face for catalog objects). One normal and colour per vertex;
/// optionally one texture coordinate per vertex and a texture that then replaces the
/// vertex colours as the surface's albedo.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Rgb> colours;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  /// Texture coordinates (u, v) as OBJ and PLY write them: (0, 0) is the image's
  /// bottom-left corner, (1, 1) its top-right; outside [0, 1] the texture repeats. Empty,
  /// or one per vertex.
  std::vector<Eigen::Vector2f> uvs;
  std::shared_ptr<const Texture> texture;  ///< needs uvs

  Eigen::AlignedBox3d Bounds() const;
  /// Throws std::invalid_argument when arrays disagree, an index is out of range or a
  /// texture has no coordinates.
  void Validate() const;
  /// Appends another mesh (used to build compound shapes). Coordinates are kept when
  /// either has them (the other's vertices get (0, 0)); a texture when only one has
  /// one. Throws std::invalid_argument when both carry different textures.
  void Append(const TriangleMesh& other);
};

/// Loads a mesh file, merging all its meshes. PLY (ascii or binary) is read by the
/// project's own strict reader: rows, counts, indices and header checked; faces of more
/// than three vertices as fans; normals, when the file has none, area-weighted. Other
/// formats (OBJ, ... whatever assimp reads) go through assimp.
/// Vertex colours are taken from the file, else from the material's diffuse colour,
/// else grey. Texture coordinates come with them when the file has them (PLY:
/// texture_u/texture_v or s/t; OBJ: vt) and the texture from the file's own reference,
/// relative to its folder (PLY: `comment TextureFile name.png`, as BOP models have it;
/// OBJ: the MTL's map_Kd). Throws std::runtime_error naming the file when it is missing
/// or empty, and naming the texture when that is missing or not an image.
/// A file read once is kept for the process (every world, its stability copies and the
/// dataset writer load the same catalog), keyed by its path, size and modification time;
/// its texture is shared. Thread-safe.
TriangleMesh LoadMesh(const std::string& path);

/// Writes binary-free ASCII PLY with normals and vertex colours, positions scaled by
/// scale (1000 writes millimetres, as the BOP format wants). Atomic (temp + rename).
/// A mesh with texture coordinates gets texture_u/texture_v; one with a texture also
/// gets `comment TextureFile <stem>.png` and that PNG beside the PLY.
void WritePly(const TriangleMesh& mesh, const std::string& path, double scale = 1.0);

/// Axis-aligned box of the given size (m), bottom face at z = 0, centred in x, y,
/// flat-shaded (24 vertices).
TriangleMesh MakeBox(const Eigen::Vector3d& size_m, const Rgb& colour);

/// Where the faces of a box lie in its texture (BoxAtlas): face f (BoxFace) fills cell
/// (f % 3, f / 3) of a 3 x 2 grid, rows counted from the image's top. In a cell, image x
/// runs along the face's first in-plane axis and image y downwards along its second:
/// side faces are upright (image up is +z), seen from outside; the top has +x to the
/// right and +y up, the bottom is the top mirrored.
/// Each face covers its cell less a margin of kBoxAtlasMargin of the cell's width on
/// every side, so that filtered lookups at an edge never reach the next cell.
enum class BoxFace { kMinusX = 0, kPlusX = 1, kMinusY = 2, kPlusY = 3, kBottom = 4, kTop = 5 };
constexpr double kBoxAtlasMargin = 1.0 / 32.0;

/// The face's axes (object frame): image right, image up, and outward normal.
struct BoxFaceAxes {
  Eigen::Vector3d right, up, normal;
};
BoxFaceAxes AxesOf(BoxFace face);

/// MakeBox with texture coordinates in metres along each face's axes (AxesOf) divided
/// by tile_m, from the face's lower left corner: a repeating texture of one tile covers
/// tile_m x tile_m of every face, as a real surface does. White vertex colours.
/// Throws std::invalid_argument unless the sizes and tile_m are positive.
TriangleMesh MakeTiledBox(const Eigen::Vector3d& size_m, double tile_m);

/// MakeBox with texture coordinates into the box atlas above (white vertex colours, no
/// texture yet: set mesh.texture, or give each instance its own when rendering).
TriangleMesh MakeAtlasBox(const Eigen::Vector3d& size_m);

/// Box like MakeBox whose sides carry vertical stripes of width stripe_m alternating
/// between colours a and b, starting with a at the -x (resp. -y) edge: the +-y faces and
/// the top and bottom are striped along x, the +-x faces along y. Faces are subdivided
/// at the stripe boundaries with duplicated vertices, so colours do not blend.
/// Throws std::invalid_argument unless every size and stripe_m is positive.
TriangleMesh MakeStripedBox(const Eigen::Vector3d& size_m, double stripe_m, const Rgb& a,
                            const Rgb& b);

/// How MakeLathe sweeps its profile: the angle range (counter-clockwise seen from +z)
/// and which ends get a flat cap.
struct LatheSweep {
  double angle0_rad = 0.0;
  double angle1_rad = 6.283185307179586;  ///< angle1_rad - angle0_rad >= 2 pi: closed
  bool cap_bottom = true;  ///< flat cap facing -z where the profile starts at radius > 0
  bool cap_top = true;     ///< flat cap facing +z where the profile ends at radius > 0
};

/// Surface of revolution about +z. profile_rz holds (radius, z) points in metres from
/// the bottom to the top, radius >= 0, z non-decreasing; it is swept in `segments` steps
/// over sweep's angle range. Normals of the swept surface are smooth (central differences
/// along the profile); caps are flat with their own vertices. A partial sweep gets
/// pie-slice caps and stays open at its two cut angles (to be joined to other pieces).
/// Throws std::invalid_argument for fewer than 2 profile points, segments < 3 for a
/// closed sweep (< 1 otherwise), a negative radius, decreasing z or an empty angle range.
TriangleMesh MakeLathe(const std::vector<Eigen::Vector2d>& profile_rz, int segments,
                       const Rgb& colour, const LatheSweep& sweep = {});

/// The (radius, z) profile of a sphere of the given diameter whose lowest flatten_m
/// are cut off (a ball resting on its flattened bottom), origin at the centre of that
/// flat face, from the cut up to latitude top_latitude_rad (pi/2: the pole, where the
/// radius is 0). The equator is always a profile point, so a lathe of it with a
/// multiple of 4 segments has bounds exactly diameter x diameter in x, y.
/// `rings` is the number of profile steps per half circle (>= 4).
std::vector<Eigen::Vector2d> SphereProfile(double diameter_m, double flatten_m, int rings,
                                           double top_latitude_rad = 1.5707963267948966);

/// Sphere of the given diameter flattened by flatten_m at the bottom (see SphereProfile),
/// bottom face at z = 0: height diameter_m - flatten_m.
TriangleMesh MakeSphere(double diameter_m, double flatten_m, const Rgb& colour,
                        int segments = 48, int rings = 24);

/// Upright cylinder of the given diameter and height, bottom face at z = 0.
TriangleMesh MakeCylinder(double diameter_m, double height_m, const Rgb& colour,
                          int segments = 48);

}  // namespace scenecheck::sim
