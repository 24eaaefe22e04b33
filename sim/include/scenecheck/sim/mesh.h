#pragma once
// Triangle meshes: the value type shared by physics (convex hulls), rendering and the
// catalog, loading through assimp, writing PLY, and the shapes the catalog is made of.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace scenecheck::sim {

using Rgb = std::array<std::uint8_t, 3>;

/// An indexed triangle mesh in metres, in the object frame O (z up, origin at the
/// centre of the bottom face for catalog objects). One normal and colour per vertex.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Rgb> colours;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  Eigen::AlignedBox3d Bounds() const;
  /// Throws std::invalid_argument when arrays disagree or an index is out of range.
  void Validate() const;
  /// Appends another mesh (used to build compound shapes).
  void Append(const TriangleMesh& other);
};

/// Loads a mesh file, merging all its meshes. PLY (ascii or binary) is read by the
/// project's own strict reader: rows, counts, indices and header checked; faces of more
/// than three vertices as fans; normals, when the file has none, area-weighted. Other
/// formats (OBJ, ... whatever assimp reads) go through assimp.
/// Vertex colours are taken from the file, else from the material's diffuse colour,
/// else grey. Throws std::runtime_error naming the file when it is missing or empty.
TriangleMesh LoadMesh(const std::string& path);

/// Writes binary-free ASCII PLY with normals and vertex colours, positions scaled by
/// scale (1000 writes millimetres, as the BOP format wants). Atomic (temp + rename).
void WritePly(const TriangleMesh& mesh, const std::string& path, double scale = 1.0);

/// Axis-aligned box of the given size (m), bottom face at z = 0, centred in x, y,
/// flat-shaded (24 vertices).
TriangleMesh MakeBox(const Eigen::Vector3d& size_m, const Rgb& colour);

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
