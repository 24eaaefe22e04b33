#include "scenecheck/harness/recording_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

#include "scenecheck/perception/one_line.h"
#include "scenecheck/sim/image_file.h"

namespace scenecheck::harness {
namespace {

using nlohmann::json;

std::string Slurp(const std::string& path, const std::string& expected) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file (expected " + expected + ")");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json Parse(const std::string& text, const std::string& path) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    std::string why = e.what();
    const std::size_t cut = why.find("] ");  // drop the library's "[json.exception...]"
    if (cut != std::string::npos) why = why.substr(cut + 2);
    throw std::runtime_error(path + ": malformed JSON: " + perception::OneLine(why, 400));
  }
}

[[noreturn]] void Bad(const std::string& where, const std::string& key, const std::string& what) {
  throw std::runtime_error(where + ": '" + key + "' " + what);
}

/// j[key]: exactly n finite numbers.
template <std::size_t N>
std::array<double, N> Numbers(const json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != N) {
    Bad(where, key, "must be a list of " + std::to_string(N) + " numbers");
  }
  std::array<double, N> v{};
  for (std::size_t i = 0; i < N; ++i) {
    const json& x = j[key][i];
    if (!x.is_number()) Bad(where, key, "must hold numbers");
    v[i] = x.get<double>();
    if (!std::isfinite(v[i])) Bad(where, key, "must hold finite numbers");
  }
  return v;
}

std::vector<std::string> Strings(const json& j, const std::string& key, const std::string& where) {
  if (!j[key].is_array()) Bad(where, key, "must be a list of facts");
  std::vector<std::string> out;
  for (const json& s : j[key]) {
    if (!s.is_string()) Bad(where, key, "must be a list of facts (strings)");
    out.push_back(s.get<std::string>());
  }
  return out;
}

/// A frame id as BOP writes it: decimal digits, 0-999999.
int FrameId(const std::string& key, const std::string& path) {
  if (key.empty() || key.size() > 6 || key.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error(path + ": frame key '" + perception::OneLine(key) +
                             "' is not a frame number 0-999999");
  }
  return std::stoi(key);
}

BopCamera CameraOf(const json& cam, const std::string& where) {
  if (!cam.is_object()) throw std::runtime_error(where + ": expected {cam_K, cam_R_w2c, ...}");
  BopCamera c;
  c.K = Numbers<9>(cam, "cam_K", where);
  if (!(c.K[0] > 0.0) || !(c.K[4] > 0.0)) Bad(where, "cam_K", "must have focal lengths fx, fy > 0");
  c.has_pose = cam.contains("cam_R_w2c") || cam.contains("cam_t_w2c");
  if (c.has_pose) {
    c.R_w2c = Numbers<9>(cam, "cam_R_w2c", where);
    c.t_w2c_mm = Numbers<3>(cam, "cam_t_w2c", where);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> M(c.R_w2c.data());
    if ((M * M.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
        !(M.determinant() > 0.0)) {
      Bad(where, "cam_R_w2c", "must be a rotation (orthonormal rows, determinant +1)");
    }
  }
  if (cam.contains("depth_scale")) {
    if (!cam["depth_scale"].is_number()) Bad(where, "depth_scale", "must be a number");
    c.depth_scale = cam["depth_scale"].get<double>();
  }
  if (!std::isfinite(c.depth_scale) || !(c.depth_scale > 0.0)) {
    Bad(where, "depth_scale", "must be a finite number > 0 (mm per depth unit)");
  }
  return c;
}

sim::ObjectState TrueObject(const json& o, const std::string& where) {
  if (!o.is_object() || !o.contains("id") || !o["id"].is_string()) {
    throw std::runtime_error(where + ": each object needs a string 'id'");
  }
  sim::ObjectState s;
  s.id = o["id"].get<std::string>();
  if (o.contains("type")) {
    if (!o["type"].is_string()) Bad(where, "type", "must be a string");
    s.type = o["type"].get<std::string>();
  }
  const auto t = Numbers<3>(o, "t_WO_m", where);
  const auto size = Numbers<3>(o, "size_m", where);
  const auto R = Numbers<9>(o, "R_WO", where);
  s.X_WO.linear() << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  s.X_WO.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  s.size_m = Eigen::Vector3d(size[0], size[1], size[2]);
  s.p_W_center = s.X_WO * Eigen::Vector3d(0, 0, 0.5 * s.size_m.z());
  return s;
}

/// Runs f with this process's stderr going to a temporary file; returns what was
/// written there (a decoder's own messages), f's result in *out.
template <typename F>
std::string CapturingStderr(F&& f) {
  std::fflush(stderr);
  std::FILE* sink = std::tmpfile();
  const int saved = sink ? ::dup(STDERR_FILENO) : -1;
  if (saved < 0) {
    if (sink) std::fclose(sink);
    f();
    return {};
  }
  ::dup2(::fileno(sink), STDERR_FILENO);
  try {
    f();
  } catch (...) {
    std::fflush(stderr);
    ::dup2(saved, STDERR_FILENO);
    ::close(saved);
    std::fclose(sink);
    throw;
  }
  std::fflush(stderr);
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  std::string said;
  std::rewind(sink);
  char buf[512];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, sink)) > 0 && said.size() < 4096) said.append(buf, n);
  std::fclose(sink);
  for (char& ch : said) {
    if (ch == '\n') ch = ' ';
  }
  while (!said.empty() && said.back() == ' ') said.pop_back();
  return said;
}

}  // namespace

std::map<int, BopCamera> ParseBopCameras(const std::string& text, const std::string& path) {
  const json cameras = Parse(text, path);
  if (!cameras.is_object() || cameras.empty()) {
    throw std::runtime_error(path + ": expected {\"<frame id>\": {cam_K, ...}}");
  }
  std::map<int, BopCamera> out;
  for (const auto& [key, value] : cameras.items()) {
    const int id = FrameId(key, path);
    out[id] = CameraOf(value, path + ": frame " + key);
  }
  return out;
}

std::map<int, BopCamera> ReadBopCameras(const std::string& path) {
  return ParseBopCameras(Slurp(path, "a BOP scene_camera.json"), path);
}

void CheckCameraFitsImage(const BopCamera& c, const cv::Size& image, const std::string& where) {
  if (!(c.K[2] >= 0.0 && c.K[2] < image.width && c.K[5] >= 0.0 && c.K[5] < image.height)) {
    Bad(where, "cam_K",
        "must have its principal point inside the " + std::to_string(image.width) + " x " +
            std::to_string(image.height) + " image");
  }
}

const std::vector<std::string>& SceneFactsFile::FactsOf(int frame) const {
  const auto it = frame_facts.find(frame);
  return it != frame_facts.end() ? it->second : facts;
}

SceneFactsFile ParseSceneFacts(const std::string& text, const std::string& path) {
  const json j = Parse(text, path);
  if (!j.is_object() || !j.contains("scene") || !j["scene"].is_object() ||
      !j["scene"].contains("objects") || !j["scene"]["objects"].is_array()) {
    throw std::runtime_error(path + ": expected 'scene': {'objects': [...]}");
  }
  SceneFactsFile out;
  for (const json& o : j["scene"]["objects"]) out.objects.push_back(TrueObject(o, path));
  if (j.contains("facts")) out.facts = Strings(j, "facts", path);
  if (j.contains("frames")) {
    if (!j["frames"].is_object()) Bad(path, "frames", "must map frame ids to {facts: [...]}");
    for (const auto& [key, f] : j["frames"].items()) {
      const int id = FrameId(key, path);
      const std::string where = path + ": frame " + key;
      if (!f.is_object()) Bad(where, key, "must be {facts: [...]}");
      if (f.contains("facts")) out.frame_facts[id] = Strings(f, "facts", where);
    }
  }
  return out;
}

SceneFactsFile ReadSceneFacts(const std::string& path) {
  return ParseSceneFacts(Slurp(path, "a scene_facts.json"), path);
}

cv::Mat DecodeImage(const std::string& bytes, int flags, const std::string& path,
                    const std::string& what) {
  // No frame of an RGB-D sensor has 64 Mpx: sim::DecodeImage refuses a header that
  // claims more before the decoder allocates for it. PNG, JPEG or TIFF, told by their signatures:
  // OpenCV would otherwise try every decoder it has, and some (DICOM's) abort the process on a
  // malformed file.
  const bool png = bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0;
  const bool jpeg = bytes.compare(0, 3, "\xff\xd8\xff") == 0;
  const bool tiff = bytes.compare(0, 4, std::string("II*\0", 4)) == 0 ||
                    bytes.compare(0, 4, std::string("MM\0*", 4)) == 0;
  if (!png && !jpeg && !tiff) {
    throw std::runtime_error(path + ": cannot read " + what + " (not a PNG, JPEG or TIFF file)");
  }
  cv::Mat image;
  std::string reason;
  const std::string said = CapturingStderr([&] {
    const cv::utils::logging::LogLevel level =
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    try {
      image = sim::DecodeImage(
          bytes, flags == cv::IMREAD_COLOR ? sim::ImageRead::kColour : sim::ImageRead::kUnchanged);
    } catch (const std::runtime_error& e) {
      reason = e.what();
      image.release();
    }
    cv::utils::logging::setLogLevel(level);
  });
  if (image.empty()) {
    const std::string why = !said.empty() ? said : !reason.empty() ? reason : "not an image";
    throw std::runtime_error(path + ": cannot read " + what + " (" + why + ")");
  }
  return image;
}

cv::Mat ReadImageFile(const std::string& path, int flags, const std::string& what) {
  return DecodeImage(Slurp(path, what), flags, path, what);
}

}  // namespace scenecheck::harness
