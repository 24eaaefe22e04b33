#include "scenecheck/sim/mesh.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "scenecheck/perception/output_file.h"
#include "scenecheck/sim/texture.h"

namespace scenecheck::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586;

std::uint8_t ToByte(float c) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
}

// Appends one planar quad with its own four vertices (flat shading). The corners may
// come in either order around the quad: the triangles are wound counter-clockwise seen
// from the side normal_O points to, so that every mesh here has outward winding.
void AddQuad(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1, const Eigen::Vector3f& p2,
             const Eigen::Vector3f& p3, const Eigen::Vector3f& normal_O, const Rgb& colour,
             TriangleMesh* mesh) {
  const auto base = static_cast<std::uint32_t>(mesh->positions.size());
  for (const Eigen::Vector3f* p : {&p0, &p1, &p2, &p3}) {
    mesh->positions.push_back(*p);
    mesh->normals.push_back(normal_O);
    mesh->colours.push_back(colour);
  }
  if ((p1 - p0).cross(p2 - p0).dot(normal_O) >= 0.0f) {
    mesh->triangles.push_back({base, base + 1, base + 2});
    mesh->triangles.push_back({base, base + 2, base + 3});
  } else {
    mesh->triangles.push_back({base, base + 2, base + 1});
    mesh->triangles.push_back({base, base + 3, base + 2});
  }
}

// One face of a box (bottom at z = 0, centred in x, y): the face whose outward normal is
// `sign` along `axis`, cut along `split_axis` into cells of width stripe_m starting at
// the face's low edge; cell k gets colour a for even k, b for odd k. With grid_m > 0 the
// cells are also cut every grid_m along the face's other axis (same colour), so that
// its edges meet the neighbouring faces' cuts: no T-junctions, no cracks in renders.
void AddBoxFace(const Eigen::Vector3d& size_m, int axis, double sign, int split_axis,
                double stripe_m, const Rgb& a, const Rgb& b, TriangleMesh* mesh,
                double grid_m = 0.0) {
  const Eigen::Vector3d lo(-0.5 * size_m.x(), -0.5 * size_m.y(), 0.0);
  const Eigen::Vector3d hi = lo + size_m;
  const int other = 3 - axis - split_axis;  // the in-plane axis that is not split
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  normal[axis] = static_cast<float>(sign);
  const double plane = sign > 0 ? hi[axis] : lo[axis];
  auto cuts = [&](int along, double width) {
    const double length = hi[along] - lo[along];
    const int n = width > 0.0 ? std::max(1, static_cast<int>(std::ceil(length / width - 1e-9))) : 1;
    std::vector<double> at;
    for (int k = 0; k < n; ++k) at.push_back(lo[along] + k * width);
    at.push_back(hi[along]);
    return at;
  };
  const std::vector<double> s_cuts = cuts(split_axis, stripe_m);
  const std::vector<double> t_cuts = cuts(other, grid_m);
  for (std::size_t k = 0; k + 1 < s_cuts.size(); ++k) {
    for (std::size_t m = 0; m + 1 < t_cuts.size(); ++m) {
      auto corner = [&](double s, double t) {
        Eigen::Vector3d p;
        p[axis] = plane;
        p[split_axis] = s;
        p[other] = t;
        return p.cast<float>().eval();
      };
      const double s0 = s_cuts[k], s1 = s_cuts[k + 1], t0 = t_cuts[m], t1 = t_cuts[m + 1];
      AddQuad(corner(s0, t0), corner(s1, t0), corner(s1, t1), corner(s0, t1), normal,
              k % 2 == 0 ? a : b, mesh);
    }
  }
}

void CheckSize(const Eigen::Vector3d& size_m, const char* what) {
  if (!(size_m.minCoeff() > 0.0) || !size_m.allFinite()) {
    throw std::invalid_argument(std::string(what) + ": every size must be positive, got [" +
                                std::to_string(size_m.x()) + ", " + std::to_string(size_m.y()) +
                                ", " + std::to_string(size_m.z()) + "]");
  }
}

// Appends an assimp mesh's vertices and triangles, transformed by the node's accumulated
// transform.
void AppendAiMesh(const aiScene& scene, const aiMesh& in, const aiMatrix4x4& X,
                  TriangleMesh* out, std::string* texture_file) {
  aiMatrix3x3 N(X);  // normals transform with the inverse transpose
  N.Inverse().Transpose();
  Rgb material_colour{128, 128, 128};
  if (in.mMaterialIndex < scene.mNumMaterials) {
    aiColor4D diffuse;
    if (aiGetMaterialColor(scene.mMaterials[in.mMaterialIndex], AI_MATKEY_COLOR_DIFFUSE,
                           &diffuse) == AI_SUCCESS) {
      material_colour = {ToByte(diffuse.r), ToByte(diffuse.g), ToByte(diffuse.b)};
    }
    aiString map;
    if (scene.mMaterials[in.mMaterialIndex]->GetTexture(aiTextureType_DIFFUSE, 0, &map) ==
            AI_SUCCESS &&
        map.length > 0) {
      if (!texture_file->empty() && *texture_file != map.C_Str()) {
        throw std::runtime_error("more than one texture (" + *texture_file + ", " +
                                 map.C_Str() + "); one per mesh file is supported");
      }
      *texture_file = map.C_Str();
    }
  }
  const bool has_uvs = in.HasTextureCoords(0);
  if (has_uvs || !out->uvs.empty()) out->uvs.resize(out->positions.size(), Eigen::Vector2f::Zero());
  const auto base = static_cast<std::uint32_t>(out->positions.size());
  for (unsigned i = 0; i < in.mNumVertices; ++i) {
    const aiVector3D p = X * in.mVertices[i];
    out->positions.emplace_back(p.x, p.y, p.z);
    Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
    if (in.HasNormals()) {
      const aiVector3D m = N * in.mNormals[i];
      n = Eigen::Vector3f(m.x, m.y, m.z);
      if (n.squaredNorm() > 0.0f) n.normalize();
    }
    out->normals.push_back(n);
    if (has_uvs) {
      out->uvs.emplace_back(in.mTextureCoords[0][i].x, in.mTextureCoords[0][i].y);
    } else if (!out->uvs.empty()) {
      out->uvs.emplace_back(0.0f, 0.0f);
    }
    if (in.HasVertexColors(0)) {
      const aiColor4D& c = in.mColors[0][i];
      out->colours.push_back({ToByte(c.r), ToByte(c.g), ToByte(c.b)});
    } else {
      out->colours.push_back(material_colour);
    }
  }
  for (unsigned f = 0; f < in.mNumFaces; ++f) {
    const aiFace& face = in.mFaces[f];
    if (face.mNumIndices != 3) continue;  // points and lines left by the importer
    out->triangles.push_back(
        {base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
  }
}

void AppendNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X_parent,
                TriangleMesh* out, std::string* texture_file) {
  const aiMatrix4x4 X = X_parent * node.mTransformation;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    AppendAiMesh(scene, *scene.mMeshes[node.mMeshes[i]], X, out, texture_file);
  }
  for (unsigned i = 0; i < node.mNumChildren; ++i) {
    AppendNode(scene, *node.mChildren[i], X, out, texture_file);
  }
}

// --- PLY structure check --------------------------------------------------------------
// assimp 5.2's PLY reader loops forever on a header without end_header, crashes on face
// indices past the vertex count and silently zero-fills a truncated body (all measured).
// So a PLY file is walked once here, header and body, before assimp sees it. Returns an
// empty string when the file is well formed, else what is wrong with it.

struct PlyProperty {
  bool list = false;
  int count_size = 0;  // bytes of a list's count (binary)
  int size = 0;        // bytes of a scalar or a list item (binary)
  bool integer = false;
  std::string name;
};
struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

// Size in bytes of a PLY scalar type, 0 if unknown; *integer tells ints from floats.
int PlyTypeSize(const std::string& type, bool* integer) {
  *integer = true;
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "int32" || type == "uint32") return 4;
  *integer = false;
  if (type == "float" || type == "float32") return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

std::vector<std::string> Words(const std::string& line) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

// Reads the body value of the given size at *pos (binary), advancing; false past the end.
bool ReadBinary(const std::string& bytes, std::size_t* pos, int size, bool integer,
                bool big_endian, double* value) {
  if (*pos + static_cast<std::size_t>(size) > bytes.size()) return false;
  unsigned char raw[8];
  std::memcpy(raw, bytes.data() + *pos, static_cast<std::size_t>(size));
  if (big_endian) std::reverse(raw, raw + size);
  *pos += static_cast<std::size_t>(size);
  // Only counts and indices are needed: read integers unsigned (a negative index is
  // caught as a huge one), floats as they are.
  if (integer) {
    std::uint32_t v = 0;
    for (int k = size - 1; k >= 0; --k) v = (v << 8) | raw[k];
    *value = v;
  } else if (size == 4) {
    float f;
    std::memcpy(&f, raw, 4);
    *value = f;
  } else {
    double d;
    std::memcpy(&d, raw, 8);
    *value = d;
  }
  return true;
}

// What a mesh needs of the header: vertices with x, y and z, faces with a vertex list.
std::string RequiredPlyProperties(const std::vector<PlyElement>& elements) {
  auto has = [](const PlyElement& e, const std::string& name, bool list) {
    for (const PlyProperty& p : e.properties) {
      if (p.name == name && p.list == list) return true;
    }
    return false;
  };
  bool vertices = false, faces = false;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex" || e.name == "face") {
      bool& seen = e.name == "vertex" ? vertices : faces;
      if (seen) return "PLY header: a second element '" + e.name + "'";
      seen = true;
    }
    if (e.name == "vertex") {
      if (!has(e, "x", false) || !has(e, "y", false) || !has(e, "z", false)) {
        return "PLY header: element 'vertex' needs properties x, y and z";
      }
    } else if (e.name == "face" && !has(e, "vertex_indices", true) &&
               !has(e, "vertex_index", true)) {
      return "PLY header: element 'face' needs a list property vertex_indices";
    }
  }
  return vertices ? "" : "PLY header: no element 'vertex'";
}

// The PLY header up to `end` (where end_header stands): its elements and format. Returns
// what is wrong with it, empty when nothing.
std::string ReadPlyHeader(const std::string& bytes, std::size_t end,
                          std::vector<PlyElement>* out_elements, std::string* out_format,
                          std::string* texture_file) {
  std::vector<PlyElement>& elements = *out_elements;
  std::string& format = *out_format;
  for (std::size_t i = 0; i < end; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if ((c < 0x20 && c != '\n' && c != '\r' && c != '\t') || c > 0x7e) {
      return "PLY header: byte " + std::to_string(i) + " is not printable ASCII";
    }
  }
  std::size_t line_start = 0;
  int line_number = 0;
  while (line_start < end) {
    std::size_t line_end = bytes.find('\n', line_start);
    if (line_end == std::string::npos || line_end > end) line_end = end;
    const std::string line = bytes.substr(line_start, line_end - line_start);
    const std::vector<std::string> w = Words(line);
    line_start = line_end + 1;
    ++line_number;
    if (line_number == 1) {
      if (w.size() != 1 || w[0] != "ply") return "not a PLY file";
      continue;
    }
    if (w.size() >= 3 && w[0] == "comment" && w[1] == "TextureFile") {
      // The name is the rest of the line: it may hold spaces.
      std::string name = line.substr(line.find("TextureFile") + 11);
      name.erase(0, name.find_first_not_of(" \t"));
      name.erase(name.find_last_not_of(" \t\r") + 1);
      *texture_file = name;
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    const std::string where = "PLY header line " + std::to_string(line_number) + ": ";
    if (w[0] == "format" && w.size() == 3) {
      if (w[2] != "1.0") return where + "format version must be 1.0";
      format = w[1];
    } else if (w[0] == "element" && w.size() == 3) {
      PlyElement e;
      e.name = w[1];
      char* tail = nullptr;
      e.count = std::strtoll(w[2].c_str(), &tail, 10);
      if (*tail != '\0' || e.count < 0) return where + "bad element count '" + w[2] + "'";
      elements.push_back(e);
    } else if (w[0] == "property" && !elements.empty() && w.size() >= 3) {
      PlyProperty p;
      bool count_integer = false;
      if (w[1] == "list" && w.size() == 5) {
        p.list = true;
        p.count_size = PlyTypeSize(w[2], &count_integer);
        p.size = PlyTypeSize(w[3], &p.integer);
        p.name = w[4];
        if (p.count_size == 0 || !count_integer || p.size == 0) {
          return where + "bad list property types";
        }
      } else if (w.size() == 3) {
        p.size = PlyTypeSize(w[1], &p.integer);
        p.name = w[2];
        if (p.size == 0) return where + "unknown property type '" + w[1] + "'";
      } else {
        return where + "bad property line";
      }
      elements.back().properties.push_back(p);
    } else {
      return where + "unexpected '" + w[0] + "'";
    }
  }
  return RequiredPlyProperties(elements);
}

// Where a vertex property's value goes in the mesh.
enum class VertexRole { kNone, kX, kY, kZ, kNx, kNy, kNz, kRed, kGreen, kBlue, kU, kV };

VertexRole RoleOf(const std::string& name) {
  static const std::pair<const char*, VertexRole> roles[] = {
      {"x", VertexRole::kX},       {"y", VertexRole::kY},         {"z", VertexRole::kZ},
      {"nx", VertexRole::kNx},     {"ny", VertexRole::kNy},       {"nz", VertexRole::kNz},
      {"red", VertexRole::kRed},   {"green", VertexRole::kGreen}, {"blue", VertexRole::kBlue},
      {"r", VertexRole::kRed},     {"g", VertexRole::kGreen},     {"b", VertexRole::kBlue},
      {"diffuse_red", VertexRole::kRed}, {"diffuse_green", VertexRole::kGreen},
      {"diffuse_blue", VertexRole::kBlue}, {"texture_u", VertexRole::kU},
      {"texture_v", VertexRole::kV}, {"s", VertexRole::kU}, {"t", VertexRole::kV}};
  for (const auto& [n, role] : roles) {
    if (name == n) return role;
  }
  return VertexRole::kNone;
}

// Stores one vertex property value (colours: integers 0-255, or floats 0-1).
void StoreVertexValue(VertexRole role, bool integer, double v, std::size_t i, TriangleMesh* m) {
  auto colour = [&](int k) {
    const double c = integer ? v : 255.0 * v;
    m->colours[i][k] = static_cast<std::uint8_t>(std::lround(std::clamp(c, 0.0, 255.0)));
  };
  switch (role) {
    case VertexRole::kX: m->positions[i].x() = static_cast<float>(v); break;
    case VertexRole::kY: m->positions[i].y() = static_cast<float>(v); break;
    case VertexRole::kZ: m->positions[i].z() = static_cast<float>(v); break;
    case VertexRole::kNx: m->normals[i].x() = static_cast<float>(v); break;
    case VertexRole::kNy: m->normals[i].y() = static_cast<float>(v); break;
    case VertexRole::kNz: m->normals[i].z() = static_cast<float>(v); break;
    case VertexRole::kRed: colour(0); break;
    case VertexRole::kGreen: colour(1); break;
    case VertexRole::kBlue: colour(2); break;
    case VertexRole::kU: m->uvs[i].x() = static_cast<float>(v); break;
    case VertexRole::kV: m->uvs[i].y() = static_cast<float>(v); break;
    case VertexRole::kNone: break;
  }
}

// Area-weighted vertex normals, for files that give none.
void SmoothNormals(TriangleMesh* m) {
  std::fill(m->normals.begin(), m->normals.end(), Eigen::Vector3f::Zero());
  for (const auto& t : m->triangles) {
    const Eigen::Vector3f n = (m->positions[t[1]] - m->positions[t[0]])
                                  .cross(m->positions[t[2]] - m->positions[t[0]]);
    for (const std::uint32_t v : t) m->normals[v] += n;
  }
  for (Eigen::Vector3f& n : m->normals) {
    const float len = n.norm();
    n = len > 0.0f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
  }
}

// Readers split lines at '\r' too: in an ascii body only "\r\n" may hold one.
std::string AsciiBodyProblem(const std::string& bytes, std::size_t body) {
  for (std::size_t i = body; i < bytes.size(); ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    const bool crlf = c == '\r' && i + 1 < bytes.size() && bytes[i + 1] == '\n';
    if ((c < 0x20 && c != '\n' && c != '\t' && !crlf) || c > 0x7e) {
      return "PLY body: byte " + std::to_string(i) + " does not belong in an ascii PLY";
    }
  }
  return "";
}

// Sizes the mesh's vertex arrays for the header's vertex element (grey, +z normals until
// read). Every value takes a byte or more: a count beyond the body is a lie, not an
// allocation.
std::string PrepareVertices(const std::vector<PlyElement>& elements, std::size_t body_bytes,
                            TriangleMesh* mesh, long long* vertex_count, bool* has_normals,
                            bool* has_uvs) {
  for (const PlyElement& e : elements) {
    if (e.name != "vertex") continue;
    *vertex_count = e.count;
    for (const PlyProperty& p : e.properties) {
      *has_normals |= RoleOf(p.name) == VertexRole::kNx;
      *has_uvs |= RoleOf(p.name) == VertexRole::kU;
    }
  }
  if (*vertex_count > static_cast<long long>(body_bytes)) {
    return "PLY header: " + std::to_string(*vertex_count) + " vertices in a body of " +
           std::to_string(body_bytes) + " bytes";
  }
  const auto nv = static_cast<std::size_t>(*vertex_count);
  mesh->positions.assign(nv, Eigen::Vector3f::Zero());
  mesh->normals.assign(nv, Eigen::Vector3f::UnitZ());
  mesh->colours.assign(nv, Rgb{128, 128, 128});
  if (*has_uvs) mesh->uvs.assign(nv, Eigen::Vector2f::Zero());
  return "";
}

// The values of a PLY body in order. Ascii: one row per line, as readers read it.
class PlyValues {
 public:
  PlyValues(const std::string& bytes, std::size_t body, bool ascii, bool big_endian)
      : bytes_(bytes), pos_(body), ascii_(ascii), big_endian_(big_endian) {}

  /// Ascii: moves to the next non-empty line; false at the end.
  bool NextRow() {
    words_.clear();
    word_ = 0;
    while (pos_ < bytes_.size() && words_.empty()) {
      std::size_t eol = bytes_.find('\n', pos_);
      if (eol == std::string::npos) eol = bytes_.size();
      words_ = Words(bytes_.substr(pos_, eol - pos_));
      pos_ = eol + 1;
    }
    return !words_.empty();
  }
  /// Ascii: every value of the row was read.
  bool RowDone() const { return word_ == words_.size(); }

  /// The next value of property p (its list count when `count`); false when it is
  /// missing, not a finite number, or an integer its type cannot hold.
  bool Next(const PlyProperty& p, bool count, double* value) {
    const bool integer = count || p.integer;
    const int size = count ? p.count_size : p.size;
    if (!ascii_) return ReadBinary(bytes_, &pos_, size, integer, big_endian_, value);
    if (word_ >= words_.size()) return false;
    const std::string& text = words_[word_++];
    char* tail = nullptr;
    *value = std::strtod(text.c_str(), &tail);
    if (*tail != '\0' || !std::isfinite(*value)) return false;
    return !integer ||
           (*value == std::floor(*value) && std::abs(*value) < std::ldexp(1.0, 8 * size));
  }

 private:
  const std::string& bytes_;
  std::size_t pos_;
  bool ascii_, big_endian_;
  std::vector<std::string> words_;
  std::size_t word_ = 0;
};

// The PLY body from `body` on, into *mesh: every value present and well-formed, every
// face index names a vertex; faces of more than 3 vertices as fans. Returns what is
// wrong with it, empty when nothing.
std::string ReadPlyBody(const std::string& bytes, std::size_t body,
                        const std::vector<PlyElement>& elements, const std::string& format,
                        TriangleMesh* mesh) {
  const bool ascii = format == "ascii";
  const bool big_endian = format == "binary_big_endian";
  if (!ascii && !big_endian && format != "binary_little_endian") {
    return "PLY header: unknown format '" + format + "'";
  }
  long long vertex_count = 0;
  bool has_normals = false, has_uvs = false;
  const std::string problem = PrepareVertices(elements, bytes.size() - body, mesh,
                                              &vertex_count, &has_normals, &has_uvs);
  if (!problem.empty()) return problem;
  std::vector<std::uint32_t> polygon;
  if (ascii) {
    const std::string problem = AsciiBodyProblem(bytes, body);
    if (!problem.empty()) return problem;
  }
  PlyValues values(bytes, body, ascii, big_endian);
  for (const PlyElement& e : elements) {
    const bool faces = e.name == "face";
    const bool vertices = e.name == "vertex";
    for (long long row = 0; row < e.count; ++row) {
      const std::string where = "PLY element '" + e.name + "' row " + std::to_string(row) +
                                " of " + std::to_string(e.count) + ": ";
      if (ascii && !values.NextRow()) return where + "missing (truncated file?)";
      for (const PlyProperty& p : e.properties) {
        double value = 0.0;
        if (!values.Next(p, p.list, &value)) return where + "missing or bad value (truncated file?)";
        if (!p.list) {
          if (vertices) StoreVertexValue(RoleOf(p.name), p.integer, value, row, mesh);
          continue;
        }
        if (value < 0.0 || value > 1e6) return where + "bad list length";
        const auto n = static_cast<long long>(value);
        const bool indices = faces && (p.name == "vertex_indices" || p.name == "vertex_index");
        if (indices && n < 3) return where + "a face needs at least 3 vertices";
        polygon.clear();
        for (long long i = 0; i < n; ++i) {
          if (!values.Next(p, false, &value)) {
            return where + "missing or bad value (truncated file?)";
          }
          if (indices && !(value >= 0.0 && value < static_cast<double>(vertex_count))) {
            return where + "vertex index " + std::to_string(static_cast<long long>(value)) +
                   ", expected < " + std::to_string(vertex_count);
          }
          if (indices) polygon.push_back(static_cast<std::uint32_t>(value));
        }
        for (std::size_t k = 2; k < polygon.size(); ++k) {
          mesh->triangles.push_back({polygon[0], polygon[k - 1], polygon[k]});
        }
      }
      if (ascii && !values.RowDone()) return where + "more values than its properties";
    }
  }
  for (const Eigen::Vector3f& v : mesh->positions) {
    if (!v.allFinite()) return "PLY body: a vertex position is not finite";
  }
  if (!has_normals) SmoothNormals(mesh);
  return "";
}

std::string ReadPly(const std::string& bytes, TriangleMesh* mesh, std::string* texture_file) {
  const std::size_t end = bytes.find("end_header");
  if (end == std::string::npos) return "PLY header has no end_header";
  std::size_t body = bytes.find('\n', end);
  body = body == std::string::npos ? bytes.size() : body + 1;
  // "end_header" alone on its line, as the format has it (readers loop on anything else).
  const std::string rest = bytes.substr(end + 10, body - (end + 10));
  if ((end > 0 && bytes[end - 1] != '\n') ||
      rest.find_first_not_of(" \t\r\n") != std::string::npos) {
    return "PLY header: 'end_header' must stand alone on its line";
  }
  std::vector<PlyElement> elements;
  std::string format;
  const std::string header = ReadPlyHeader(bytes, end, &elements, &format, texture_file);
  if (!header.empty()) return header;
  return ReadPlyBody(bytes, body, elements, format, mesh);
}

void AppendNumber(float value, std::string* out) {
  // Shortest text that reads back to the same float: exact, locale-free, deterministic.
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, result.ptr);
}

}  // namespace

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& p : positions) box.extend(p.cast<double>());
  return box;
}

void TriangleMesh::Validate() const {
  if (normals.size() != positions.size() || colours.size() != positions.size()) {
    throw std::invalid_argument(
        "triangle mesh: expected one normal and one colour per vertex, got " +
        std::to_string(positions.size()) + " positions, " + std::to_string(normals.size()) +
        " normals, " + std::to_string(colours.size()) + " colours");
  }
  if (!uvs.empty() && uvs.size() != positions.size()) {
    throw std::invalid_argument("triangle mesh: expected no texture coordinates or one per vertex, got " +
                                std::to_string(uvs.size()) + " for " +
                                std::to_string(positions.size()) + " vertices");
  }
  if (texture && uvs.empty()) {
    throw std::invalid_argument("triangle mesh: a texture needs texture coordinates");
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (std::uint32_t index : triangles[t]) {
      if (index >= positions.size()) {
        throw std::invalid_argument("triangle mesh: triangle " + std::to_string(t) +
                                    " uses vertex " + std::to_string(index) + ", expected < " +
                                    std::to_string(positions.size()));
      }
    }
  }
}

void TriangleMesh::Append(const TriangleMesh& other) {
  if (texture && other.texture && texture->hash != other.texture->hash) {
    throw std::invalid_argument("triangle mesh: cannot join meshes with different textures");
  }
  if (!texture) texture = other.texture;
  if (!uvs.empty() || !other.uvs.empty()) {
    uvs.resize(positions.size(), Eigen::Vector2f::Zero());
    if (other.uvs.empty()) {
      uvs.resize(positions.size() + other.positions.size(), Eigen::Vector2f::Zero());
    } else {
      uvs.insert(uvs.end(), other.uvs.begin(), other.uvs.end());
    }
  }
  const auto base = static_cast<std::uint32_t>(positions.size());
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  colours.insert(colours.end(), other.colours.begin(), other.colours.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

namespace {

// A mesh file in any other format assimp reads. Throws std::runtime_error(reason).
TriangleMesh ReadWithAssimp(const std::string& path, std::string* texture_file) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
  if (scene == nullptr) throw std::runtime_error(importer.GetErrorString());
  if (scene->mRootNode == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0) {
    throw std::runtime_error("incomplete scene");
  }
  // assimp 5.2's JoinIdenticalVertices merges vertices that differ only in colour (the
  // seams of a striped box, measured), so it runs only on files without vertex colours.
  // Normals are generated only where missing.
  bool coloured = false;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) coloured |= scene->mMeshes[i]->HasVertexColors(0);
  scene = importer.ApplyPostProcessing(
      (coloured ? 0u : static_cast<unsigned>(aiProcess_JoinIdenticalVertices)) |
      aiProcess_GenSmoothNormals);
  if (scene == nullptr) throw std::runtime_error(importer.GetErrorString());
  TriangleMesh mesh;
  AppendNode(*scene, *scene->mRootNode, aiMatrix4x4(), &mesh, texture_file);
  return mesh;
}

}  // namespace

namespace {

TriangleMesh ReadMeshFile(const std::string& path) {
  auto fail = [&path](const std::string& reason) {
    return std::runtime_error(path + ": cannot read mesh: " + reason);
  };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw fail("no such file");
  std::ifstream file(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (!file && !file.eof()) throw fail("cannot open file");
  // PLY (by extension or by its magic in any case) is read here, strictly: assimp's
  // reader loops, aborts or corrupts memory on some malformed files (found by fuzzing).
  // Other formats go to assimp.
  std::string ext = std::filesystem::path(path).extension().string();
  std::string magic = bytes.substr(0, 3);
  for (std::string* s : {&ext, &magic}) {
    for (char& ch : *s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  }
  TriangleMesh mesh;
  std::string texture_file;
  if (ext == ".ply" || magic == "ply") {
    const std::string problem = ReadPly(bytes, &mesh, &texture_file);
    if (!problem.empty()) throw fail(problem);
  } else {
    try {
      mesh = ReadWithAssimp(path, &texture_file);
    } catch (const std::runtime_error& e) {
      throw fail(e.what());
    }
  }
  if (mesh.triangles.empty()) throw fail("no triangles");
  if (!texture_file.empty()) {
    if (mesh.uvs.empty()) throw fail("texture " + texture_file + " but no texture coordinates");
    const std::filesystem::path texture_path(texture_file);
    mesh.texture = LoadTexture(texture_path.is_absolute()
                                   ? texture_file
                                   : (std::filesystem::path(path).parent_path() / texture_path).string());
  }
  try {
    mesh.Validate();
  } catch (const std::invalid_argument& e) {
    throw fail(e.what());
  }
  return mesh;
}

}  // namespace

TriangleMesh LoadMesh(const std::string& path) {
  // The file's identity: a file rewritten in place gets a new size or time.
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const auto stamp = std::filesystem::last_write_time(path, ec);
  if (ec) return ReadMeshFile(path);  // it throws the reason
  const std::string key =
      path + '\n' + std::to_string(size) + '\n' + std::to_string(stamp.time_since_epoch().count());
  static std::mutex mu;
  static std::map<std::string, std::shared_ptr<const TriangleMesh>> read;
  {
    const std::lock_guard<std::mutex> lock(mu);
    if (const auto it = read.find(key); it != read.end()) return *it->second;
  }
  auto mesh = std::make_shared<const TriangleMesh>(ReadMeshFile(path));
  const std::lock_guard<std::mutex> lock(mu);
  read.emplace(key, mesh);
  return *mesh;
}

void WritePly(const TriangleMesh& mesh, const std::string& path, double scale) {
  mesh.Validate();
  if (!(scale > 0.0)) {
    throw std::invalid_argument(path + ": PLY scale must be positive, got " +
                                std::to_string(scale));
  }
  std::string text;
  text.reserve(64 * mesh.positions.size() + 16 * mesh.triangles.size() + 512);
  text += "ply\nformat ascii 1.0\n";
  if (mesh.texture) {
    const std::string texture_name = std::filesystem::path(path).stem().string() + ".png";
    WriteTexturePng(*mesh.texture,
                    (std::filesystem::path(path).parent_path() / texture_name).string());
    text += "comment TextureFile " + texture_name + "\n";
  }
  text += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
  text += "property float x\nproperty float y\nproperty float z\n";
  text += "property float nx\nproperty float ny\nproperty float nz\n";
  text += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (!mesh.uvs.empty()) text += "property float texture_u\nproperty float texture_v\n";
  text += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  text += "property list uchar uint vertex_indices\nend_header\n";
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3f p = (mesh.positions[i].cast<double>() * scale).cast<float>();
    for (int k = 0; k < 3; ++k) {
      AppendNumber(p[k], &text);
      text += ' ';
    }
    for (int k = 0; k < 3; ++k) {
      AppendNumber(mesh.normals[i][k], &text);
      text += ' ';
    }
    const Rgb& c = mesh.colours[i];
    text += std::to_string(c[0]) + ' ' + std::to_string(c[1]) + ' ' + std::to_string(c[2]);
    if (!mesh.uvs.empty()) {
      for (int k = 0; k < 2; ++k) {
        text += ' ';
        AppendNumber(mesh.uvs[i][k], &text);
      }
    }
    text += '\n';
  }
  for (const auto& t : mesh.triangles) {
    text += "3 " + std::to_string(t[0]) + ' ' + std::to_string(t[1]) + ' ' +
            std::to_string(t[2]) + '\n';
  }

  perception::WriteOutputFile(path, text);
}

TriangleMesh MakeBox(const Eigen::Vector3d& size_m, const Rgb& colour) {
  CheckSize(size_m, "MakeBox");
  TriangleMesh mesh;
  const double whole = 2.0 * size_m.maxCoeff();  // one cell per face
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      AddBoxFace(size_m, axis, sign, (axis + 1) % 3, whole, colour, colour, &mesh);
    }
  }
  return mesh;
}

BoxFaceAxes AxesOf(BoxFace face) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  switch (face) {
    case BoxFace::kMinusX: return {-y, z, -x};
    case BoxFace::kPlusX: return {y, z, x};
    case BoxFace::kMinusY: return {x, z, -y};
    case BoxFace::kPlusY: return {-x, z, y};
    case BoxFace::kBottom: return {x, -y, -z};
    case BoxFace::kTop: return {x, y, z};
  }
  throw std::invalid_argument("AxesOf: unknown box face");
}

namespace {

// A box whose faces get texture coordinates from uv(face, a, b): a, b in [0, 1] along the
// face's right and up axes.
template <typename Uv>
TriangleMesh TexturedBox(const Eigen::Vector3d& size_m, const Uv& uv) {
  TriangleMesh mesh;
  const Eigen::Vector3d centre(0.0, 0.0, 0.5 * size_m.z());
  for (int f = 0; f < 6; ++f) {
    const BoxFaceAxes axes = AxesOf(static_cast<BoxFace>(f));
    const double half_r = 0.5 * std::abs(axes.right.dot(size_m));
    const double half_u = 0.5 * std::abs(axes.up.dot(size_m));
    const Eigen::Vector3d face_centre =
        centre + 0.5 * std::abs(axes.normal.dot(size_m)) * axes.normal;
    const double a[4] = {0, 1, 1, 0}, b[4] = {0, 0, 1, 1};
    Eigen::Vector3f corners[4];
    for (int k = 0; k < 4; ++k) {
      corners[k] = (face_centre + (2.0 * a[k] - 1.0) * half_r * axes.right +
                    (2.0 * b[k] - 1.0) * half_u * axes.up)
                       .cast<float>();
    }
    AddQuad(corners[0], corners[1], corners[2], corners[3], axes.normal.cast<float>(),
            Rgb{255, 255, 255}, &mesh);
    for (int k = 0; k < 4; ++k) {
      mesh.uvs.push_back(uv(f, a[k], b[k], 2.0 * half_r, 2.0 * half_u).template cast<float>());
    }
  }
  return mesh;
}

}  // namespace

TriangleMesh MakeTiledBox(const Eigen::Vector3d& size_m, double tile_m) {
  CheckSize(size_m, "MakeTiledBox");
  if (!(tile_m > 0.0)) throw std::invalid_argument("MakeTiledBox: tile_m must be positive");
  return TexturedBox(size_m, [tile_m](int, double a, double b, double width, double height) {
    return Eigen::Vector2d(a * width / tile_m, b * height / tile_m);
  });
}

TriangleMesh MakeAtlasBox(const Eigen::Vector3d& size_m) {
  CheckSize(size_m, "MakeAtlasBox");
  return TexturedBox(size_m, [](int f, double a, double b, double, double) {
    const double m = kBoxAtlasMargin;
    const double x_image = (f % 3 + m + a * (1.0 - 2.0 * m)) / 3.0;
    const double y_from_top = (f / 3 + m + (1.0 - b) * (1.0 - 2.0 * m)) / 2.0;
    return Eigen::Vector2d(x_image, 1.0 - y_from_top);
  });
}

TriangleMesh MakeStripedBox(const Eigen::Vector3d& size_m, double stripe_m, const Rgb& a,
                            const Rgb& b) {
  CheckSize(size_m, "MakeStripedBox");
  if (!(stripe_m > 0.0)) {
    throw std::invalid_argument("MakeStripedBox: stripe width must be positive, got " +
                                std::to_string(stripe_m));
  }
  TriangleMesh mesh;
  for (double sign : {-1.0, 1.0}) {
    AddBoxFace(size_m, 0, sign, 1, stripe_m, a, b, &mesh);  // +-x faces: stripes along y
    AddBoxFace(size_m, 1, sign, 0, stripe_m, a, b, &mesh);  // +-y faces: along x
    // Top and bottom: along x, and cut along y where the +-x faces are, to meet them.
    AddBoxFace(size_m, 2, sign, 0, stripe_m, a, b, &mesh, stripe_m);
  }
  return mesh;
}

TriangleMesh MakeLathe(const std::vector<Eigen::Vector2d>& profile_rz, int segments,
                       const Rgb& colour, const LatheSweep& sweep) {
  const double range = sweep.angle1_rad - sweep.angle0_rad;
  const bool closed = range >= kTwoPi - 1e-9;
  if (profile_rz.size() < 2) {
    throw std::invalid_argument("MakeLathe: need at least 2 profile points, got " +
                                std::to_string(profile_rz.size()));
  }
  if (!(range > 0.0)) throw std::invalid_argument("MakeLathe: empty angle range");
  if (segments < (closed ? 3 : 1)) {
    throw std::invalid_argument("MakeLathe: too few segments (" + std::to_string(segments) +
                                ")");
  }
  for (std::size_t i = 0; i < profile_rz.size(); ++i) {
    if (!(profile_rz[i].x() >= 0.0) || (i > 0 && profile_rz[i].y() < profile_rz[i - 1].y())) {
      throw std::invalid_argument("MakeLathe: profile point " + std::to_string(i) +
                                  " needs radius >= 0 and z not below the previous point");
    }
  }

  const int rings = static_cast<int>(profile_rz.size());
  const int columns = closed ? segments : segments + 1;
  std::vector<double> cos_a(columns), sin_a(columns);
  for (int j = 0; j < columns; ++j) {
    const double a = closed ? sweep.angle0_rad + kTwoPi * j / segments
                            : sweep.angle0_rad + range * j / segments;
    cos_a[j] = std::cos(a);
    sin_a[j] = std::sin(a);
  }

  TriangleMesh mesh;
  // Side surface: one vertex per (profile point, column). The profile normal comes from
  // the chord between the neighbouring points; for evenly sampled circles that is the
  // exact radial direction.
  for (int k = 0; k < rings; ++k) {
    const Eigen::Vector2d t =
        profile_rz[std::min(k + 1, rings - 1)] - profile_rz[std::max(k - 1, 0)];
    Eigen::Vector2d n_rz(t.y(), -t.x());
    n_rz = n_rz.norm() > 0.0 ? n_rz.normalized() : Eigen::Vector2d(0.0, 1.0);
    const double r = profile_rz[k].x();
    const double z = profile_rz[k].y();
    for (int j = 0; j < columns; ++j) {
      mesh.positions.emplace_back(static_cast<float>(r * cos_a[j]),
                                  static_cast<float>(r * sin_a[j]), static_cast<float>(z));
      mesh.normals.emplace_back(static_cast<float>(n_rz.x() * cos_a[j]),
                                static_cast<float>(n_rz.x() * sin_a[j]),
                                static_cast<float>(n_rz.y()));
      mesh.colours.push_back(colour);
    }
  }
  auto index = [columns](int k, int j) {
    return static_cast<std::uint32_t>(k * columns + j % columns);
  };
  for (int k = 0; k + 1 < rings; ++k) {
    for (int j = 0; j < segments; ++j) {
      // Counter-clockwise seen from outside: along the sweep, then up the profile.
      const std::uint32_t a = index(k, j), b = index(k, j + 1);
      const std::uint32_t c = index(k + 1, j + 1), d = index(k + 1, j);
      if (profile_rz[k].x() > 0.0) mesh.triangles.push_back({a, b, c});
      if (profile_rz[k + 1].x() > 0.0) mesh.triangles.push_back({a, c, d});
    }
  }

  // Flat caps (pie slices for a partial sweep), with their own vertices and normals.
  auto add_cap = [&](const Eigen::Vector2d& rz, float normal_z) {
    const auto centre = static_cast<std::uint32_t>(mesh.positions.size());
    const float z = static_cast<float>(rz.y());
    mesh.positions.emplace_back(0.0f, 0.0f, z);
    for (int j = 0; j < columns; ++j) {
      mesh.positions.emplace_back(static_cast<float>(rz.x() * cos_a[j]),
                                  static_cast<float>(rz.x() * sin_a[j]), z);
    }
    for (int j = 0; j <= columns; ++j) {
      mesh.normals.emplace_back(0.0f, 0.0f, normal_z);
      mesh.colours.push_back(colour);
    }
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t p = centre + 1 + j % columns;
      const std::uint32_t q = centre + 1 + (j + 1) % columns;
      if (normal_z > 0.0f) {
        mesh.triangles.push_back({centre, p, q});
      } else {
        mesh.triangles.push_back({centre, q, p});
      }
    }
  };
  if (sweep.cap_bottom && profile_rz.front().x() > 0.0) add_cap(profile_rz.front(), -1.0f);
  if (sweep.cap_top && profile_rz.back().x() > 0.0) add_cap(profile_rz.back(), 1.0f);
  return mesh;
}

std::vector<Eigen::Vector2d> SphereProfile(double diameter_m, double flatten_m, int rings,
                                           double top_latitude_rad) {
  const double radius = 0.5 * diameter_m;
  if (!(diameter_m > 0.0) || !(flatten_m >= 0.0) || !(flatten_m < radius)) {
    throw std::invalid_argument("SphereProfile: need diameter > 0 and 0 <= flatten < radius");
  }
  if (rings < 4) throw std::invalid_argument("SphereProfile: need rings >= 4");
  const double centre_z = radius - flatten_m;
  const double bottom = std::asin((flatten_m - radius) / radius);  // latitude of the cut
  if (!(top_latitude_rad > bottom) || top_latitude_rad > 0.5 * M_PI) {
    throw std::invalid_argument("SphereProfile: top latitude must lie above the cut, <= pi/2");
  }
  const double step = M_PI / rings;
  std::vector<Eigen::Vector2d> profile;
  auto add = [&](double latitude) {
    double r = radius * std::cos(latitude);
    // cos(pi/2) is 6e-17: put the poles exactly on the axis.
    if (std::abs(std::abs(latitude) - 0.5 * M_PI) < 1e-12) r = 0.0;
    const double z = latitude == bottom ? 0.0 : centre_z + radius * std::sin(latitude);
    profile.emplace_back(r, z);
  };
  // Below the equator (or up to the top, if that is lower) ...
  const double lower_end = std::min(0.0, top_latitude_rad);
  const int n_low = std::max(1, static_cast<int>(std::ceil((lower_end - bottom) / step - 1e-9)));
  for (int i = 0; i < n_low; ++i) add(bottom + (lower_end - bottom) * i / n_low);
  add(lower_end);
  // ... then from the equator up, so the equator is a sample.
  if (top_latitude_rad > 0.0) {
    const int n_high = std::max(1, static_cast<int>(std::ceil(top_latitude_rad / step - 1e-9)));
    for (int i = 1; i <= n_high; ++i) {
      add(i == n_high ? top_latitude_rad : top_latitude_rad * i / n_high);
    }
  }
  return profile;
}

TriangleMesh MakeSphere(double diameter_m, double flatten_m, const Rgb& colour, int segments,
                        int rings) {
  return MakeLathe(SphereProfile(diameter_m, flatten_m, rings), segments, colour);
}

TriangleMesh MakeCylinder(double diameter_m, double height_m, const Rgb& colour, int segments) {
  if (!(diameter_m > 0.0) || !(height_m > 0.0)) {
    throw std::invalid_argument("MakeCylinder: diameter and height must be positive");
  }
  return MakeLathe({{0.5 * diameter_m, 0.0}, {0.5 * diameter_m, height_m}}, segments, colour);
}

}  // namespace scenecheck::sim
