#include "scenecheck/sim/mesh.h"

#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace scenecheck::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kPi = 3.14159265358979323846;

// Volume enclosed by a closed, outward-wound surface (divergence theorem). Positive
// only if every triangle faces outwards; it does not need shared vertex indices.
double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[t[2]].cast<double>();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

// Every triangle's geometric normal agrees with its vertices' normals.
void ExpectWindingMatchesNormals(const TriangleMesh& mesh) {
  int disagree = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f n = (mesh.positions[t[1]] - mesh.positions[t[0]])
                                  .cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    for (std::uint32_t i : t) {
      if (n.dot(mesh.normals[i]) <= 0.0f) ++disagree;
    }
  }
  EXPECT_EQ(disagree, 0);
}

// A closed surface without cracks or T-junctions: with vertices welded by position
// (seams and caps duplicate them), every edge is used once in each direction.
bool IsWatertight(const TriangleMesh& mesh) {
  std::map<std::array<long long, 3>, int> weld;
  std::vector<int> id(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3f& p = mesh.positions[i];
    const std::array<long long, 3> key = {std::llround(p.x() * 1e6), std::llround(p.y() * 1e6),
                                          std::llround(p.z() * 1e6)};
    id[i] = weld.emplace(key, static_cast<int>(weld.size())).first->second;
  }
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = id[t[k]], b = id[t[(k + 1) % 3]];
      if (a != b) ++edges[{a, b}];
    }
  }
  for (const auto& [edge, count] : edges) {
    const auto twin = edges.find({edge.second, edge.first});
    if (count != 1 || twin == edges.end() || twin->second != 1) return false;
  }
  return !edges.empty();
}

void ExpectBounds(const TriangleMesh& mesh, const Eigen::Vector3d& min,
                  const Eigen::Vector3d& max, double tolerance) {
  const Eigen::AlignedBox3d box = mesh.Bounds();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(box.min()[k], min[k], tolerance) << "axis " << k;
    EXPECT_NEAR(box.max()[k], max[k], tolerance) << "axis " << k;
  }
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("scenecheck_mesh_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string File(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string LoadError(const std::string& path) {
  try {
    LoadMesh(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MakeBox, HasTheSizeVolumeAndOutwardFaces) {
  const TriangleMesh box = MakeBox({0.3, 0.2, 0.1}, {10, 20, 30});
  box.Validate();
  EXPECT_EQ(box.positions.size(), 24u);
  EXPECT_EQ(box.triangles.size(), 12u);
  ExpectBounds(box, {-0.15, -0.1, 0.0}, {0.15, 0.1, 0.1}, 1e-7);
  EXPECT_NEAR(SignedVolume(box), 0.3 * 0.2 * 0.1, 1e-9);
  ExpectWindingMatchesNormals(box);
  EXPECT_TRUE(IsWatertight(box));
  for (const Rgb& c : box.colours) EXPECT_EQ(c, (Rgb{10, 20, 30}));
}

TEST(MakeBox, RejectsNonPositiveSizes) {
  EXPECT_THROW(MakeBox({0.1, 0.0, 0.1}, {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(MakeBox({0.1, -0.1, 0.1}, {0, 0, 0}), std::invalid_argument);
}

TEST(MakeStripedBox, EachStripeHasOneColourAlternatingFromTheLowEdge) {
  const Eigen::Vector3d size(0.30, 0.20, 0.15);
  const double stripe = 0.05;
  const Rgb a{200, 0, 0}, b{0, 0, 200};
  const TriangleMesh box = MakeStripedBox(size, stripe, a, b);
  box.Validate();
  ExpectBounds(box, {-0.15, -0.1, 0.0}, {0.15, 0.1, 0.15}, 1e-7);
  EXPECT_NEAR(SignedVolume(box), size.prod(), 1e-9);
  ExpectWindingMatchesNormals(box);
  EXPECT_TRUE(IsWatertight(box));  // stripe cuts meet across the box's edges
  std::set<int> stripes_seen;
  for (const auto& t : box.triangles) {
    // Seams are duplicated: a triangle never mixes colours.
    ASSERT_EQ(box.colours[t[0]], box.colours[t[1]]);
    ASSERT_EQ(box.colours[t[0]], box.colours[t[2]]);
    const Eigen::Vector3f centroid =
        (box.positions[t[0]] + box.positions[t[1]] + box.positions[t[2]]) / 3.0f;
    // +-x faces are striped along y, the others along x.
    const bool x_face = std::abs(std::abs(box.normals[t[0]].x()) - 1.0f) < 1e-6f;
    const double along = x_face ? centroid.y() + 0.5 * size.y() : centroid.x() + 0.5 * size.x();
    const int k = static_cast<int>(std::floor(along / stripe));
    stripes_seen.insert(k);
    EXPECT_EQ(box.colours[t[0]], k % 2 == 0 ? a : b) << "stripe " << k;
  }
  EXPECT_EQ(stripes_seen.size(), 6u);  // 0.30 m / 0.05 m
}

TEST(MakeLathe, CylinderEnclosesThePolygonalPrismVolume) {
  const int n = 32;
  const TriangleMesh cylinder = MakeCylinder(0.1, 0.2, {1, 2, 3}, n);
  cylinder.Validate();
  // A prism over the inscribed regular n-gon.
  const double area = 0.5 * n * std::sin(2.0 * kPi / n) * 0.05 * 0.05;
  EXPECT_NEAR(SignedVolume(cylinder), area * 0.2, 1e-9);
  ExpectBounds(cylinder, {-0.05, -0.05, 0.0}, {0.05, 0.05, 0.2}, 1e-7);
  ExpectWindingMatchesNormals(cylinder);
  EXPECT_TRUE(IsWatertight(cylinder));
  // Side normals are radial and horizontal; caps face -z and +z.
  for (std::size_t i = 0; i < cylinder.positions.size(); ++i) {
    const Eigen::Vector3f& n_O = cylinder.normals[i];
    EXPECT_NEAR(n_O.norm(), 1.0f, 1e-6f);
    if (std::abs(n_O.z()) < 0.5f) {
      const Eigen::Vector2f radial = cylinder.positions[i].head<2>().normalized();
      EXPECT_NEAR(n_O.head<2>().dot(radial), 1.0f, 1e-6f);
    }
  }
}

TEST(MakeLathe, PartialSweepsTileTheFullOne) {
  const std::vector<Eigen::Vector2d> profile = SphereProfile(0.2, 0.01, 16);
  const TriangleMesh full = MakeLathe(profile, 48, {9, 9, 9});
  TriangleMesh pieces;
  for (int g = 0; g < 6; ++g) {
    LatheSweep sweep;
    sweep.angle0_rad = g * kPi / 3.0;
    sweep.angle1_rad = (g + 1) * kPi / 3.0;
    pieces.Append(MakeLathe(profile, 8, {9, 9, 9}, sweep));
  }
  pieces.Validate();
  EXPECT_EQ(pieces.triangles.size(), full.triangles.size());
  EXPECT_NEAR(SignedVolume(pieces), SignedVolume(full), 1e-9);
  ExpectWindingMatchesNormals(pieces);
  EXPECT_TRUE(IsWatertight(pieces));
  EXPECT_TRUE(IsWatertight(full));
}

TEST(MakeLathe, RejectsBadProfiles) {
  const Rgb c{0, 0, 0};
  EXPECT_THROW(MakeLathe({{0.1, 0.0}}, 16, c), std::invalid_argument);
  EXPECT_THROW(MakeLathe({{0.1, 0.0}, {-0.1, 0.1}}, 16, c), std::invalid_argument);
  EXPECT_THROW(MakeLathe({{0.1, 0.1}, {0.1, 0.0}}, 16, c), std::invalid_argument);
  EXPECT_THROW(MakeLathe({{0.1, 0.0}, {0.1, 0.1}}, 2, c), std::invalid_argument);
  LatheSweep empty;
  empty.angle1_rad = empty.angle0_rad;
  EXPECT_THROW(MakeLathe({{0.1, 0.0}, {0.1, 0.1}}, 16, c, empty), std::invalid_argument);
}

TEST(MakeSphere, IsARoundBallWithAFlatBottom) {
  const double diameter = 0.1, flatten = 0.003, radius = 0.05;
  const TriangleMesh ball = MakeSphere(diameter, flatten, {5, 6, 7}, 64, 32);
  ball.Validate();
  ExpectBounds(ball, {-radius, -radius, 0.0}, {radius, radius, diameter - flatten}, 1e-7);
  // Sphere minus the cut-off cap of height h: pi h^2 (3R - h) / 3; the mesh is inscribed.
  const double exact = 4.0 / 3.0 * kPi * std::pow(radius, 3) -
                       kPi * flatten * flatten * (3.0 * radius - flatten) / 3.0;
  EXPECT_NEAR(SignedVolume(ball), exact, 0.01 * exact);
  EXPECT_LT(SignedVolume(ball), exact);
  ExpectWindingMatchesNormals(ball);
  EXPECT_TRUE(IsWatertight(ball));
  // Off the flat bottom, vertices lie on the sphere and normals point away from its centre.
  const Eigen::Vector3f centre(0.0f, 0.0f, static_cast<float>(radius - flatten));
  for (std::size_t i = 0; i < ball.positions.size(); ++i) {
    if (ball.normals[i].z() < -0.999f && ball.positions[i].z() < 1e-7f) continue;  // base
    const Eigen::Vector3f d = ball.positions[i] - centre;
    EXPECT_NEAR(d.norm(), radius, 1e-6);
    EXPECT_GT(ball.normals[i].dot(d.normalized()), 0.995f);
  }
}

TEST(TriangleMesh, ValidateNamesTheProblem) {
  TriangleMesh mesh = MakeBox({1, 1, 1}, {0, 0, 0});
  mesh.triangles.push_back({0, 1, 99});
  try {
    mesh.Validate();
    FAIL() << "expected invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("vertex 99"));
  }
  mesh = MakeBox({1, 1, 1}, {0, 0, 0});
  mesh.colours.pop_back();
  EXPECT_THROW(mesh.Validate(), std::invalid_argument);
}

TEST(TriangleMesh, AppendOffsetsIndices) {
  TriangleMesh a = MakeBox({1, 1, 1}, {0, 0, 0});
  TriangleMesh b = MakeBox({0.5, 0.5, 0.5}, {1, 1, 1});
  for (auto& p : b.positions) p.z() += 2.0f;
  a.Append(b);
  a.Validate();
  EXPECT_EQ(a.positions.size(), 48u);
  EXPECT_NEAR(SignedVolume(a), 1.0 + 0.125, 1e-6);
  ExpectBounds(a, {-0.5, -0.5, 0.0}, {0.5, 0.5, 2.5}, 1e-7);
}

TEST(WritePly, RoundTripsThroughLoadMesh) {
  TempDir dir;
  const TriangleMesh pin_like = MakeLathe({{0.02, 0.0}, {0.04, 0.1}, {0.01, 0.2}, {0.0, 0.25}},
                                          24, {12, 200, 77});
  const std::string path = dir.File("lathe.ply");
  WritePly(pin_like, path);
  const TriangleMesh loaded = LoadMesh(path);
  loaded.Validate();
  ASSERT_EQ(loaded.triangles.size(), pin_like.triangles.size());
  EXPECT_LE(loaded.positions.size(), pin_like.positions.size());
  for (const Rgb& c : loaded.colours) EXPECT_EQ(c, (Rgb{12, 200, 77}));
  EXPECT_TRUE(loaded.Bounds().isApprox(pin_like.Bounds(), 1e-6));
  EXPECT_NEAR(SignedVolume(loaded), SignedVolume(pin_like), 1e-9);
  ExpectWindingMatchesNormals(loaded);
  // Nothing but the target is left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(WritePly, SameMeshGivesTheSameBytes) {
  TempDir dir;
  const TriangleMesh ball = MakeSphere(0.1, 0.003, {1, 2, 3});
  WritePly(ball, dir.File("a.ply"));
  WritePly(ball, dir.File("b.ply"));
  auto bytes = [](const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  };
  const std::string a = bytes(dir.File("a.ply"));
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, bytes(dir.File("b.ply")));
}

TEST(WritePly, ScaleWritesMillimetres) {
  TempDir dir;
  const std::string path = dir.File("box_mm.ply");
  WritePly(MakeBox({0.06, 0.06, 0.06}, {1, 2, 3}), path, 1000.0);
  ExpectBounds(LoadMesh(path), {-30, -30, 0}, {30, 30, 60}, 1e-4);
}

TEST(WritePly, KeepsColourSeamsApart) {
  TempDir dir;
  const std::string path = dir.File("striped.ply");
  const TriangleMesh box = MakeStripedBox({0.3, 0.2, 0.15}, 0.05, {255, 0, 0}, {0, 0, 255});
  WritePly(box, path);
  const TriangleMesh loaded = LoadMesh(path);
  // Joining identical vertices must not merge the two colours of a seam.
  for (const auto& t : loaded.triangles) {
    EXPECT_EQ(loaded.colours[t[0]], loaded.colours[t[1]]);
    EXPECT_EQ(loaded.colours[t[0]], loaded.colours[t[2]]);
  }
}

TEST(WritePly, UnwritablePathThrowsNamingIt) {
  const std::string path = "/nonexistent_dir_scenecheck/x.ply";
  try {
    WritePly(MakeBox({1, 1, 1}, {0, 0, 0}), path);
    FAIL() << "expected runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), StartsWith(path));
  }
}

TEST(LoadMesh, TakesColourFromTheMaterialWhenVerticesHaveNone) {
  TempDir dir;
  WriteText(dir.File("quad.mtl"), "newmtl orange\nKd 1.0 0.5 0.0\n");
  WriteText(dir.File("quad.obj"),
            "mtllib quad.mtl\nusemtl orange\n"
            "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const TriangleMesh quad = LoadMesh(dir.File("quad.obj"));
  EXPECT_EQ(quad.triangles.size(), 2u);  // triangulated
  ExpectBounds(quad, {0, 0, 0}, {2, 1, 0}, 1e-7);
  for (const Rgb& c : quad.colours) EXPECT_EQ(c, (Rgb{255, 128, 0}));
  for (const Eigen::Vector3f& n : quad.normals) EXPECT_NEAR(std::abs(n.z()), 1.0f, 1e-6f);
}

TEST(LoadMesh, MissingFileThrowsNamingIt) {
  const std::string path = "/nonexistent_dir_scenecheck/missing.ply";
  EXPECT_THAT(LoadError(path), StartsWith(path + ": cannot read mesh: "));
}

const char kPlyHeader[] =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

TEST(LoadMesh, CorruptFileThrowsNamingIt) {
  TempDir dir;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"no_end_header.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nthis is not a header\n"},
      {"truncated.ply", std::string(kPlyHeader) + "0 0 0\n1 0\n"},
      {"bad_index.ply", std::string(kPlyHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"},
      {"binary_truncated.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 300\nproperty float x\n"
       "property float y\nproperty float z\nelement face 100\n"
       "property list uchar int vertex_indices\nend_header\nabc"},
      {"garbage.ply", "\x01\x02 not a mesh at all"},
      {"empty.ply", ""},
  };
  for (const auto& [name, text] : cases) {
    const std::string path = dir.File(name);
    WriteText(path, text);
    EXPECT_THAT(LoadError(path), StartsWith(path + ": cannot read mesh: ")) << name;
  }
  EXPECT_THAT(LoadError(dir.File("bad_index.ply")), HasSubstr("vertex index 7, expected < 3"));
}

// Files the fuzzer made that assimp's PLY reader looped on, aborted on or corrupted memory
// with; the project's reader refuses each with what is wrong.
TEST(LoadMesh, MalformedPlyFoundByFuzzingIsRefusedWithTheReason) {
  TempDir dir;
  const std::string rows = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string header(kPlyHeader);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string h = header;
    h.replace(h.find(from), from.size(), to);
    return h;
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {header.substr(0, header.size() - 1) + "\xf6\xcf 0\n" + rows,
       "'end_header' must stand alone on its line"},
      {"pLy" + header.substr(3) + rows, "not a PLY file"},
      {header + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "a face needs at least 3 vertices"},
      {with("ascii 1.0", "ascii \xff\xff1.0") + rows, "is not printable ASCII"},
      {with("ascii 1.0", "ascii 2.0") + rows, "format version must be 1.0"},
      {with("property float y\n", "property float \x01y\n") + rows, "not printable ASCII"},
      {with("property float y\n", "property float w\n") + rows, "needs properties x, y and z"},
      {header + "0 0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "more values than its properties"},
      {header + "0 0\n0 1 0 0\n0 1 0\n3 0 1 2\n", "missing or bad value"},
      {header + "0 \r0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "does not belong in an ascii PLY"},
      {header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n", "missing or bad value"},
      {with("element face 1\n", "element vertex 9\nproperty float x\nproperty float y\n"
                                 "property float z\nelement face 1\n") + rows,
       "a second element 'vertex'"},
      {with("element vertex 3", "element vertex 99999999999") + rows, "vertices in a body of"},
  };
  int k = 0;
  for (const auto& [text, reason] : cases) {
    const std::string path = dir.File("fuzzed" + std::to_string(k++) + ".ply");
    WriteText(path, text);
    const std::string error = LoadError(path);
    EXPECT_THAT(error, StartsWith(path + ": cannot read mesh: ")) << k;
    EXPECT_THAT(error, HasSubstr(reason)) << k;
  }
}

TEST(LoadMesh, PolygonsBecomeFansAndMissingNormalsAreComputed) {
  TempDir dir;
  const std::string path = dir.File("quad.ply");
  WriteText(path, "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                  "property float y\nproperty float z\nelement face 1\n"
                  "property list uchar int vertex_indices\nend_header\n"
                  "0 0 0\n2 0 0\n2 1 0\n0 1 0\n4 0 1 2 3\n");
  const TriangleMesh quad = LoadMesh(path);
  ASSERT_EQ(quad.triangles.size(), 2u);
  EXPECT_EQ(quad.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  for (const Eigen::Vector3f& n : quad.normals) EXPECT_NEAR(n.z(), 1.0f, 1e-6f);  // ccw: +z
  for (const Rgb& c : quad.colours) EXPECT_EQ(c, (Rgb{128, 128, 128}));
}

TEST(LoadMesh, ReadsBinaryPly) {
  TempDir dir;
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nelement face 1\nproperty list uchar uint vertex_indices\n"
      "end_header\n";
  const float xyz[3][3] = {{0, 0, 0}, {0.5f, 0, 0}, {0, 0.25f, 0.1f}};
  for (const auto& p : xyz) {
    bytes.append(reinterpret_cast<const char*>(p), sizeof(p));  // x86: little endian
    bytes += "\x0a\x14\x1e";                                       // (10, 20, 30)
  }
  const std::uint32_t face[3] = {0, 1, 2};
  bytes += '\x03';
  bytes.append(reinterpret_cast<const char*>(face), sizeof(face));
  const std::string path = dir.File("binary.ply");
  std::ofstream(path, std::ios::binary) << bytes;
  const TriangleMesh mesh = LoadMesh(path);
  ASSERT_EQ(mesh.triangles.size(), 1u);
  ExpectBounds(mesh, {0, 0, 0}, {0.5, 0.25, 0.1}, 1e-7);
  for (const Rgb& c : mesh.colours) EXPECT_EQ(c, (Rgb{10, 20, 30}));
}

TEST(LoadMesh, FileWithoutTrianglesThrows) {
  TempDir dir;
  const std::string path = dir.File("points.ply");
  WriteText(path, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
                  "end_header\n0 0 0\n1 0 0\n0 1 0\n");
  EXPECT_THAT(LoadError(path), StartsWith(path + ": cannot read mesh: "));
}

// The committed catalog: every mesh it names loads, has the catalog's size and the
// object-frame convention (origin at the centre of the bottom face).
TEST(Catalog, EveryMeshLoadsWithTheCatalogSize) {
  const std::string dir = std::string(SCENECHECK_SOURCE_DIR) + "/meshes/";
  const YAML::Node catalog = YAML::LoadFile(dir + "catalog.yaml");
  const YAML::Node types = catalog["types"];
  ASSERT_TRUE(types.IsMap());
  std::set<std::string> names;
  for (const auto& entry : types) {
    const std::string name = entry.first.as<std::string>();
    names.insert(name);
    SCOPED_TRACE(name);
    const YAML::Node& spec = entry.second;
    const TriangleMesh mesh = LoadMesh(dir + spec["mesh"].as<std::string>());
    const Eigen::AlignedBox3d box = mesh.Bounds();
    Eigen::Vector3d size = Eigen::Vector3d::Ones();  // unknown_box: the unit box, scaled
    if (!spec["size"].IsNull()) {
      const auto s = spec["size"].as<std::vector<double>>();
      ASSERT_EQ(s.size(), 3u);
      size = Eigen::Vector3d(s[0], s[1], s[2]);
    }
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(box.sizes()[k], size[k], 1e-3) << "axis " << k;
    EXPECT_NEAR(box.min().z(), 0.0, 1e-3);
    EXPECT_NEAR(box.center().x(), 0.0, 1e-3);
    EXPECT_NEAR(box.center().y(), 0.0, 1e-3);
    // Colour regions (stripes, gores) have their own vertices: no triangle blends two.
    int mixed = 0;
    for (const auto& t : mesh.triangles) {
      mixed += mesh.colours[t[0]] != mesh.colours[t[1]] || mesh.colours[t[0]] != mesh.colours[t[2]];
    }
    EXPECT_EQ(mixed, 0);
    EXPECT_GT(SignedVolume(mesh), 0.0);
    EXPECT_TRUE(IsWatertight(mesh));
    EXPECT_TRUE(spec["friction"].IsDefined());
    EXPECT_TRUE(spec["mass"].IsDefined() || spec["density"].IsDefined());
  }
  for (const char* required : {"red_block", "green_block", "blue_block", "yellow_block",
                               "blue_pin", "red_pin", "purple_ball", "pink_ball", "beach_ball",
                               "black_box", "striped_box", "unknown_box"}) {
    EXPECT_EQ(names.count(required), 1u) << required;
  }
}

}  // namespace
}  // namespace scenecheck::sim
