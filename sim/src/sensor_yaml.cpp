// Camera presets (sim/cameras.yaml) and scene overrides of them.
#include "sensor_yaml.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "yaml_util.h"

namespace scenecheck::sim {
namespace {

using yaml::Fail;

constexpr double kDegToRad = M_PI / 180.0;

bool Bool(const std::string& file, const YAML::Node& map, const std::string& key) {
  const YAML::Node n = map[key];
  if (!n.IsScalar()) Fail(file, n.IsDefined() ? n : map, "'" + key + "' must be true or false");
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    Fail(file, n, "'" + key + "' must be true or false, got '" + n.Scalar() + "'");
  }
}

/// A named double field of a mapping, read when present.
struct NumberField {
  const char* key;
  double* value;
};
struct BoolField {
  const char* key;
  bool* value;
};

void ReadNumbers(const std::string& file, const YAML::Node& map, const std::string& what,
                 const std::vector<NumberField>& fields) {
  std::vector<std::string> keys;
  for (const auto& f : fields) keys.emplace_back(f.key);
  yaml::OnlyKeys(file, map, keys, what);
  for (const auto& f : fields) {
    if (map[f.key]) *f.value = yaml::Number(file, map, f.key);
  }
}

void ReadNoise(const std::string& file, const YAML::Node& n, SensorModel* m) {
  DepthNoiseParams& d = m->depth;
  const std::vector<BoolField> fields{
      {"range", &d.range},     {"quantisation", &d.quantisation}, {"axial", &d.axial},
      {"lateral", &d.lateral}, {"silhouettes", &d.silhouettes},   {"shadow", &d.shadow},
      {"grazing", &d.grazing}, {"colour", &m->colour.noise}};
  if (n.IsScalar()) {
    // `noise: false` / `noise: true`: every switch at once.
    YAML::Node wrap;
    wrap["noise"] = n;
    const bool all = Bool(file, wrap, "noise");
    for (const auto& f : fields) *f.value = all;
    return;
  }
  std::vector<std::string> keys;
  for (const auto& f : fields) keys.emplace_back(f.key);
  yaml::OnlyKeys(file, n, keys, "'noise'");
  for (const auto& f : fields) {
    if (n[f.key]) *f.value = Bool(file, n, f.key);
  }
}

}  // namespace

void ApplyCameraFields(const std::string& file, const YAML::Node& map,
                       const std::vector<std::string>& extra_keys, SensorModel* m) {
  std::vector<std::string> keys{"width",   "height", "hfov_deg", "vfov_deg",    "fx",
                                "fy",      "cx",     "cy",       "min_range_m", "max_range_m",
                                "rate_hz", "depth",  "colour",   "noise"};
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  yaml::OnlyKeys(file, map, keys, "a camera");

  // Optics. Fields of view and a pinhole are two ways to say the same thing: either the
  // image size and fields of view (principal point centred) or explicit fx, fy, cx, cy.
  const perception::CameraIntrinsics& K = m->K;
  int width = K.width(), height = K.height();
  if (map["width"]) width = yaml::Integer(file, map, "width");
  if (map["height"]) height = yaml::Integer(file, map, "height");
  if (width <= 0 || height <= 0) Fail(file, map, "camera 'width' and 'height' must be positive");
  const bool fov = map["hfov_deg"] || map["vfov_deg"];
  const bool pinhole = map["fx"] || map["fy"] || map["cx"] || map["cy"];
  if (fov && pinhole) {
    Fail(file, map, "give a camera's 'hfov_deg'/'vfov_deg' or 'fx'/'fy'/'cx'/'cy', not both");
  }
  double min_range = K.min_range_m(), max_range = K.max_range_m();
  if (map["min_range_m"]) min_range = yaml::Number(file, map, "min_range_m");
  if (map["max_range_m"]) max_range = yaml::Number(file, map, "max_range_m");
  if (!(min_range > 0.0) || !(min_range < max_range)) {
    Fail(file, map, "camera needs 0 < 'min_range_m' < 'max_range_m'");
  }
  try {
    if (pinhole) {
      double fx = K.fx(), fy = K.fy(), cx = K.cx(), cy = K.cy();
      if (map["fx"]) fx = yaml::Number(file, map, "fx");
      if (map["fy"]) fy = yaml::Number(file, map, "fy");
      if (map["cx"]) cx = yaml::Number(file, map, "cx");
      if (map["cy"]) cy = yaml::Number(file, map, "cy");
      m->K = perception::CameraIntrinsics(width, height, fx, fy, cx, cy, min_range, max_range);
    } else {
      double hfov = K.hfov_rad(), vfov = K.vfov_rad();
      if (map["hfov_deg"]) hfov = yaml::Number(file, map, "hfov_deg") * kDegToRad;
      if (map["vfov_deg"]) vfov = yaml::Number(file, map, "vfov_deg") * kDegToRad;
      m->K = perception::CameraIntrinsics::FromFieldOfView(width, height, hfov, vfov, min_range,
                                                           max_range);
    }
  } catch (const std::invalid_argument& e) {
    Fail(file, map, e.what());
  }
  if (map["rate_hz"]) m->rate_hz = yaml::Number(file, map, "rate_hz");

  if (const YAML::Node d = map["depth"]) {
    DepthNoiseParams& p = m->depth;
    ReadNumbers(file, d, "'depth'",
                {{"baseline_m", &p.baseline_m},
                 {"disparity_focal_px", &p.disparity_focal_px},
                 {"disparity_step_px", &p.disparity_step_px},
                 {"axial_sigma_a_m", &p.axial_sigma_a_m},
                 {"axial_sigma_b_per_m", &p.axial_sigma_b_per_m},
                 {"axial_sigma_z0_m", &p.axial_sigma_z0_m},
                 {"lateral_sigma_px", &p.lateral_sigma_px},
                 {"edge_disparity_px", &p.edge_disparity_px},
                 {"max_incidence_deg", &p.max_incidence_deg}});
  }
  if (const YAML::Node c = map["colour"]) {
    ReadNumbers(file, c, "'colour'",
                {{"read_sigma", &m->colour.read_sigma}, {"shot_gain", &m->colour.shot_gain}});
  }
  if (const YAML::Node n = map["noise"]) ReadNoise(file, n, m);
  try {
    m->Validate();
  } catch (const std::invalid_argument& e) {
    Fail(file, map, e.what());
  }
}

SensorModel ParseSceneCamera(const std::string& file, const YAML::Node& node,
                             const SensorPresets& presets, std::string* preset_name) {
  auto get = [&](const std::string& name, const YAML::Node& at) -> SensorModel {
    if (!presets.Has(name)) {
      std::string known;
      for (const auto& n : presets.Names()) known += (known.empty() ? "" : ", ") + n;
      Fail(file, at,
           "unknown camera preset '" + name + "' (" + presets.path() + " has: " + known + ")");
    }
    return presets.Get(name);
  };
  if (node.IsScalar()) {
    *preset_name = node.Scalar();
    return get(*preset_name, node);
  }
  if (!node.IsMap()) {
    Fail(file, node, "'camera' must be a preset name or {preset: NAME, <field>: value, ...}");
  }
  if (!node["preset"]) Fail(file, node, "'camera' needs 'preset' (e.g. {preset: xtion, ...})");
  *preset_name = yaml::String(file, node, "preset");
  SensorModel model = get(*preset_name, node["preset"]);
  ApplyCameraFields(file, node, {"preset"}, &model);
  return model;
}

SensorPresets SensorPresets::Load(const std::string& path) {
  return yaml::Guarded(path, [&] {
    const YAML::Node root = yaml::LoadFile(path);
    yaml::OnlyKeys(path, root, {"presets"}, "the camera presets file");
    const YAML::Node list = root["presets"];
    if (!list || !list.IsMap() || list.size() == 0) {
      Fail(path, list ? list : root, "'presets' must map preset names to cameras");
    }
    SensorPresets out;
    out.path_ = path;
    for (const auto& kv : list) {
      const std::string name = kv.first.Scalar();
      const YAML::Node n = kv.second;
      // Every field of a preset is required but the depth and colour constants (their
      // defaults are the Xtion's, sensor.h): a preset says all of what it is.
      for (const char* key : {"width", "height", "min_range_m", "max_range_m", "rate_hz", "noise"}) {
        if (!n.IsMap() || !n[key]) Fail(path, n, "camera preset '" + name + "' needs '" + key + "'");
      }
      if (!n["hfov_deg"] && !n["fx"]) {
        Fail(path, n,
             "camera preset '" + name + "' needs 'hfov_deg'/'vfov_deg' or 'fx'/'fy'/'cx'/'cy'");
      }
      // The starting point only supplies defaults for the constants; the optics are all given.
      SensorModel model{name,
                        perception::CameraIntrinsics::FromFieldOfView(640, 480, 58.0 * kDegToRad,
                                                                      45.0 * kDegToRad, 0.8, 3.5),
                        30.0, DepthNoiseParams{}, ColourNoiseParams{}};
      ApplyCameraFields(path, n, {}, &model);
      out.presets_.emplace(name, std::move(model));
    }
    return out;
  });
}

std::string SensorPresets::DefaultPath() {
  if (const char* env = std::getenv("SCENECHECK_CAMERAS"); env != nullptr && *env != '\0') {
    return env;
  }
  return std::string(SCENECHECK_SOURCE_DIR) + "/sim/cameras.yaml";
}

const SensorModel& SensorPresets::Get(const std::string& name) const {
  const auto it = presets_.find(name);
  if (it == presets_.end()) {
    std::string known;
    for (const auto& n : Names()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument(path_ + ": unknown camera preset '" + name +
                                "' (expected one of: " + known + ")");
  }
  return it->second;
}

std::vector<std::string> SensorPresets::Names() const {
  std::vector<std::string> names;
  for (const auto& kv : presets_) names.push_back(kv.first);
  return names;
}

SensorModel SensorPreset(const std::string& name) {
  return SensorPresets::Load(SensorPresets::DefaultPath()).Get(name);
}

}  // namespace scenecheck::sim
