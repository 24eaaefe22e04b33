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

/// Loads a mesh file (PLY, OBJ, ... whatever assimp reads), merging all its meshes.
/// Vertex colours are taken from the file, else from the material's diffuse colour,
/// else grey. Throws std::runtime_error naming the file when it is missing or empty.
TriangleMesh LoadMesh(const std::string& path);

/// Writes binary-free ASCII PLY with normals and vertex colours, positions scaled by
/// scale (1000 writes millimetres, as the BOP format wants). Atomic (temp + rename).
void WritePly(const TriangleMesh& mesh, const std::string& path, double scale = 1.0);

/// Axis-aligned box of the given size (m), bottom face at z = 0, centred in x, y,
/// flat-shaded (24 vertices).
TriangleMesh MakeBox(const Eigen::Vector3d& size_m, const Rgb& colour);

}  // namespace scenecheck::sim
