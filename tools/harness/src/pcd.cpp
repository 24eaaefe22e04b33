#include "scenecheck/harness/pcd.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "scenecheck/perception/one_line.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;

struct Field {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  int offset = 0;  // bytes into a point (binary) or column (ascii, in values)
};

struct Header {
  std::vector<Field> fields;
  int width = 0, height = 0, points = 0;
  std::string data;
  int point_bytes = 0;
  int values = 0;  // per point (ascii columns)
};

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + perception::OneLine(what, 400));
}

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

int ToInt(const std::string& path, const std::string& key, const std::string& text) {
  try {
    std::size_t used = 0;
    const long v = std::stol(text, &used);
    if (used != text.size() || v < 0 || v > std::numeric_limits<int>::max()) throw 0;
    return static_cast<int>(v);
  } catch (...) {
    Fail(path, "header " + key + ": expected a non-negative integer, got '" + text + "'");
  }
}

// Reads the header lines up to and including DATA; leaves `in` at the first data byte.
Header ReadHeader(std::istream& in, const std::string& path) {
  Header h;
  std::vector<std::string> sizes, types, counts;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> w = Words(line);
    if (w.empty()) continue;
    const std::string& key = w[0];
    const std::vector<std::string> rest(w.begin() + 1, w.end());
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      for (const std::string& n : rest) h.fields.push_back({n});
    } else if (key == "SIZE") {
      sizes = rest;
    } else if (key == "TYPE") {
      types = rest;
    } else if (key == "COUNT") {
      counts = rest;
    } else if (key == "WIDTH" && rest.size() == 1) {
      h.width = ToInt(path, key, rest[0]);
    } else if (key == "HEIGHT" && rest.size() == 1) {
      h.height = ToInt(path, key, rest[0]);
    } else if (key == "POINTS" && rest.size() == 1) {
      h.points = ToInt(path, key, rest[0]);
    } else if (key == "DATA" && rest.size() == 1) {
      h.data = rest[0];
      break;
    } else {
      Fail(path, "not a PCD header line: '" + line + "'");
    }
  }
  if (h.data.empty()) Fail(path, "not a PCD file (expected a header ending in DATA)");
  if (h.fields.empty() || sizes.size() != h.fields.size() || types.size() != h.fields.size() ||
      (!counts.empty() && counts.size() != h.fields.size())) {
    Fail(path, "header: FIELDS, SIZE, TYPE and COUNT must list as many entries");
  }
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    Field& f = h.fields[i];
    f.size = ToInt(path, "SIZE", sizes[i]);
    if (types[i].size() != 1 || std::string("FUI").find(types[i][0]) == std::string::npos) {
      Fail(path, "header TYPE: expected F, U or I, got '" + types[i] + "'");
    }
    f.type = types[i][0];
    f.count = counts.empty() ? 1 : ToInt(path, "COUNT", counts[i]);
    if (f.count < 1 || f.count > 64) Fail(path, "header COUNT: expected 1 to 64 per field");
    if (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8) {
      Fail(path, "header SIZE: expected 1, 2, 4 or 8 bytes, got " + sizes[i]);
    }
    f.offset = h.point_bytes;
    h.point_bytes += f.size * f.count;
    h.values += f.count;
  }
  if (h.width <= 0 || h.height <= 0) Fail(path, "header: WIDTH and HEIGHT must be > 0");
  if (h.width > 20000 || h.height > 20000 || h.width * std::int64_t{h.height} > 50000000) {
    Fail(path, "header: WIDTH x HEIGHT beyond any sensor's image (at most 20000 x 20000, "
               "50 million points)");
  }
  if (h.points == 0) h.points = h.width * h.height;
  if (h.points != h.width * h.height) Fail(path, "header: POINTS must be WIDTH x HEIGHT");
  if (h.height == 1) {
    Fail(path,
         "unorganised cloud (HEIGHT 1): an RGB-D frame needs the sensor's image "
         "grid (WIDTH x HEIGHT as captured)");
  }
  return h;
}

// LZF (the compression of DATA binary_compressed): literal runs and back references.
std::vector<char> Lzf(const std::vector<char>& in, std::size_t out_size, const std::string& path) {
  std::vector<char> out(out_size);
  std::size_t i = 0, o = 0;
  const auto bad = [&] { Fail(path, "corrupt compressed data"); };
  while (i < in.size()) {
    const unsigned ctrl = static_cast<unsigned char>(in[i++]);
    if (ctrl < 32) {
      const std::size_t n = ctrl + 1;
      if (i + n > in.size() || o + n > out_size) bad();
      std::memcpy(out.data() + o, in.data() + i, n);
      i += n;
      o += n;
      continue;
    }
    std::size_t n = ctrl >> 5;
    if (n == 7) {
      if (i >= in.size()) bad();
      n += static_cast<unsigned char>(in[i++]);
    }
    n += 2;
    if (i >= in.size()) bad();
    const std::size_t back = ((ctrl & 0x1f) << 8) + static_cast<unsigned char>(in[i++]) + 1;
    if (back > o || o + n > out_size) bad();
    for (std::size_t k = 0; k < n; ++k, ++o) out[o] = out[o - back];  // may overlap
  }
  if (o != out_size) bad();
  return out;
}

double Value(const char* p, const Field& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      } else if (f.size == 8) {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
      break;
    case 'U': {
      std::uint64_t v = 0;
      std::memcpy(&v, p, f.size);
      return static_cast<double>(v);
    }
    case 'I': {
      std::int64_t v = 0;
      std::memcpy(&v, p, f.size);
      if (f.size < 8 && (v >> (8 * f.size - 1)) & 1) v -= std::int64_t{1} << (8 * f.size);
      return static_cast<double>(v);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::uint32_t Packed(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

const Field* Find(const Header& h, const std::string& name) {
  for (const Field& f : h.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

// Reads the points of an ascii body into the binary layout of the header.
std::vector<char> AsciiBody(std::istream& in, const Header& h, const std::string& path) {
  std::vector<char> body(static_cast<std::size_t>(h.points) * h.point_bytes);
  std::string token;
  for (int i = 0; i < h.points; ++i) {
    char* point = body.data() + static_cast<std::size_t>(i) * h.point_bytes;
    for (const Field& f : h.fields) {
      for (int c = 0; c < f.count; ++c) {
        if (!(in >> token))
          Fail(path,
               "truncated: " + std::to_string(i) + " of " + std::to_string(h.points) + " points");
        char* dst = point + f.offset + c * f.size;
        const double v =
            token == "nan" || token == "NaN" ? std::nan("") : std::strtod(token.c_str(), nullptr);
        if (f.type == 'F' && f.size == 4) {
          const float x = static_cast<float>(v);
          std::memcpy(dst, &x, 4);
        } else if (f.type == 'F') {
          std::memcpy(dst, &v, 8);
        } else {
          // rgb written as an integer, labels: whole numbers
          if (!(std::abs(v) < 9.2e18)) Fail(path, "ascii value '" + token + "' is not a whole number");
          const std::uint64_t u = static_cast<std::uint64_t>(static_cast<std::int64_t>(v));
          std::memcpy(dst, &u, f.size);
        }
      }
    }
  }
  return body;
}

}  // namespace

std::vector<std::string> PcdFilesIn(const std::string& path) {
  if (fs::is_regular_file(path)) return {path};
  if (!fs::is_directory(path)) {
    throw std::runtime_error(path +
                             ": no such file or folder (expected a PCD file or a folder of them)");
  }
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(path)) {
    if (e.is_regular_file() && e.path().extension() == ".pcd") out.push_back(e.path().string());
  }
  if (out.empty()) throw std::runtime_error(path + ": no .pcd file in the folder");
  // learn2 before learn10: by the number in the name, then by name.
  auto number = [](const std::string& p) {
    const std::string s = fs::path(p).stem().string();
    std::size_t i = s.size();
    while (i > 0 && std::isdigit(static_cast<unsigned char>(s[i - 1]))) --i;
    return std::make_pair(s.substr(0, i), i < s.size() ? std::stol(s.substr(i)) : -1L);
  };
  std::sort(out.begin(), out.end(),
            [&](const std::string& a, const std::string& b) { return number(a) < number(b); });
  return out;
}

PcdCloud ReadPcd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open file (expected a PCD point cloud)");
  const Header h = ReadHeader(in, path);
  const Field* x = Find(h, "x");
  const Field* y = Find(h, "y");
  const Field* z = Find(h, "z");
  if (!x || !y || !z) Fail(path, "expected fields x, y and z");
  const Field* colour = Find(h, "rgb") ? Find(h, "rgb") : Find(h, "rgba");
  const Field* label = Find(h, "label");
  if ((colour && colour->size != 4) || (label && label->size != 4)) {
    Fail(path, "rgb/rgba and label must be 4 bytes");
  }

  const std::size_t n = static_cast<std::size_t>(h.points);
  std::vector<char> body;
  bool field_major = false;
  if (h.data == "ascii") {
    body = AsciiBody(in, h, path);
  } else if (h.data == "binary") {
    body.resize(n * h.point_bytes);
    in.read(body.data(), static_cast<std::streamsize>(body.size()));
    if (static_cast<std::size_t>(in.gcount()) != body.size()) Fail(path, "truncated binary data");
  } else if (h.data == "binary_compressed") {
    std::uint32_t sizes[2];
    in.read(reinterpret_cast<char*>(sizes), sizeof sizes);
    if (!in) Fail(path, "truncated compressed data");
    if (sizes[1] != n * h.point_bytes) Fail(path, "compressed data of the wrong size");
    // LZF never grows data by more than one byte in 32.
    if (sizes[0] > sizes[1] + sizes[1] / 32 + 64) Fail(path, "corrupt compressed data size");
    std::vector<char> packed(sizes[0]);
    in.read(packed.data(), static_cast<std::streamsize>(packed.size()));
    if (static_cast<std::size_t>(in.gcount()) != packed.size())
      Fail(path, "truncated compressed data");
    body = Lzf(packed, sizes[1], path);
    field_major = true;  // each field's values for all points, one field after another
  } else {
    Fail(path, "DATA must be ascii, binary or binary_compressed, got '" + h.data + "'");
  }

  // Where field f of point i is.
  auto at = [&](const Field& f, std::size_t i) {
    return field_major ? body.data() + n * f.offset + i * f.size * f.count
                       : body.data() + i * h.point_bytes + f.offset;
  };
  PcdCloud cloud;
  cloud.width = h.width;
  cloud.height = h.height;
  cloud.has_colour = colour != nullptr;
  cloud.xyz.resize(n);
  cloud.rgb.assign(n, {0, 0, 0});
  if (label) cloud.label.resize(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p(static_cast<float>(Value(at(*x, i), *x)),
                            static_cast<float>(Value(at(*y, i), *y)),
                            static_cast<float>(Value(at(*z, i), *z)));
    const bool ok = p.allFinite() && p.z() > 0.0f;
    cloud.xyz[i] = ok ? p : Eigen::Vector3f(nan, nan, nan);
    cloud.valid += ok;
    if (colour) {
      const std::uint32_t v = Packed(at(*colour, i));
      cloud.rgb[i] = {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 8),
                      static_cast<std::uint8_t>(v)};
    }
    if (label) cloud.label[i] = Packed(at(*label, i));
  }
  return cloud;
}

void WritePcd(const std::string& path, const PcdCloud& cloud) {
  const bool labelled = !cloud.label.empty();
  std::ostringstream out;
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb"
      << (labelled ? " label" : "") << "\nSIZE 4 4 4 4" << (labelled ? " 4" : "")
      << "\nTYPE F F F U" << (labelled ? " U" : "") << "\nCOUNT 1 1 1 1" << (labelled ? " 1" : "")
      << "\nWIDTH " << cloud.width << "\nHEIGHT " << cloud.height
      << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << cloud.xyz.size() << "\nDATA binary\n";
  for (std::size_t i = 0; i < cloud.xyz.size(); ++i) {
    out.write(reinterpret_cast<const char*>(cloud.xyz[i].data()), 12);
    const auto& c = cloud.rgb[i];
    const std::uint32_t v = (std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) | c[2];
    out.write(reinterpret_cast<const char*>(&v), 4);
    if (labelled) out.write(reinterpret_cast<const char*>(&cloud.label[i]), 4);
  }
  perception::WriteOutputFile(path, out.str());
}

perception::CameraIntrinsics IntrinsicsOf(const PcdCloud& cloud, double min_range_m,
                                          double max_range_m, const std::string& where) {
  // Two independent lines: u against x/z, v against y/z.
  Eigen::Matrix2d Au = Eigen::Matrix2d::Zero(), Av = Eigen::Matrix2d::Zero();
  Eigen::Vector2d bu = Eigen::Vector2d::Zero(), bv = Eigen::Vector2d::Zero();
  int used = 0;
  for (int v = 0; v < cloud.height; v += 2) {
    for (int u = 0; u < cloud.width; u += 2) {
      const Eigen::Vector3f& p = cloud.xyz[static_cast<std::size_t>(v) * cloud.width + u];
      if (!(p.z() > 0.0f)) continue;
      const Eigen::Vector2d a(p.x() / p.z(), 1.0), b(p.y() / p.z(), 1.0);
      Au += a * a.transpose();
      bu += a * u;
      Av += b * b.transpose();
      bv += b * v;
      ++used;
    }
  }
  if (used < 100) {
    throw std::runtime_error(where + ": too few points with a reading (" + std::to_string(used) +
                             ") to recover the camera's intrinsics");
  }
  const Eigen::Vector2d su = Au.ldlt().solve(bu), sv = Av.ldlt().solve(bv);
  if (!su.allFinite() || !sv.allFinite() || !(su[0] > 1.0) || !(sv[0] > 1.0)) {
    throw std::runtime_error(where + ": the points do not lie on a pinhole camera's rays");
  }
  return perception::CameraIntrinsics(cloud.width, cloud.height, su[0], sv[0], su[1], sv[1],
                                      min_range_m, max_range_m);
}

perception::RgbdFrame FrameOf(const PcdCloud& cloud, const perception::CameraIntrinsics& K,
                              const Eigen::Isometry3d& X_WC, double stamp_s, int index) {
  cv::Mat bgr(cloud.height, cloud.width, CV_8UC3), depth(cloud.height, cloud.width, CV_32FC1);
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < cloud.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * cloud.width + u;
      const float z = cloud.xyz[i].z();
      depth.at<float>(v, u) = z > 0.0f ? z : 0.0f;
      bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(cloud.rgb[i][2], cloud.rgb[i][1], cloud.rgb[i][0]);
    }
  }
  return perception::RgbdFrame(bgr, depth, K, X_WC, stamp_s, index);
}

}  // namespace scenecheck::harness
