#include "scenecheck/harness/training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/mesh.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Bumped whenever the way views are made changes without a parameter saying so.
constexpr const char* kTrainingFormat = "training-2";
// Pixels around the object's bounding sphere in a training render.
constexpr int kRenderMarginPx = 24;

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// FNV-1a, 64 bit: a stable digest (std::hash is not stable across builds).
struct Digest {
  std::uint64_t h = 1469598103934665603ull;
  void Add(const std::string& s) {
    for (unsigned char c : s) {
      h ^= c;
      h *= 1099511628211ull;
    }
    h ^= 0xff;  // separator: ("ab", "c") differs from ("a", "bc")
    h *= 1099511628211ull;
  }
  std::string Hex() const {
    std::ostringstream s;
    s << std::hex << std::setw(16) << std::setfill('0') << h;
    return s.str();
  }
};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read the mesh file");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> TrainedTypes(const sim::Catalog& catalog, const TrainingParams& params) {
  std::vector<std::string> types;
  if (params.types.empty()) {
    for (const std::string& t : catalog.Types()) {
      if (!catalog.Get(t).parametric()) types.push_back(t);
    }
  } else {
    for (const std::string& t : params.types) {
      if (catalog.Get(t).parametric()) {
        throw std::invalid_argument("training: type '" + t + "' has no fixed size to train");
      }
      types.push_back(t);
    }
    std::sort(types.begin(), types.end());
    types.erase(std::unique(types.begin(), types.end()), types.end());
  }
  return types;
}

// The camera of a training view: looking along +x_W at the object's centre from the
// given elevation, like the robot, so that the scenes' light falls as it does there.
Eigen::Isometry3d ViewCamera(const Eigen::Vector3d& centre_W, double elevation_rad, double distance_m) {
  const Eigen::Vector3d eye =
      centre_W + distance_m * Eigen::Vector3d(-std::cos(elevation_rad), 0.0, std::sin(elevation_rad));
  const Eigen::Vector3d z = (centre_W - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear().col(0) = x;
  X_WC.linear().col(1) = y;
  X_WC.linear().col(2) = z;
  X_WC.translation() = eye;
  return X_WC;
}

/// Renders one object alone at a given yaw from a given view.
class ObjectRenderer {
 public:
  ObjectRenderer(const sim::CatalogEntry& entry, const TrainingParams& params, sim::Renderer* r)
      : entry_(entry),
        params_(params),
        renderer_(r),
        size_(*entry.size_m),
        centre_(0.0, 0.0, 0.5 * size_.z()),
        radius_(0.5 * size_.norm()),
        K_(MakeK()) {
    mesh_ = renderer_->AddMesh(sim::LoadMesh(entry.mesh_path));
  }

  const perception::CameraIntrinsics& K() const { return K_; }

  void Render(double yaw_rad, const Eigen::Isometry3d& X_WC, sim::RenderOutput* out) {
    sim::RenderItem item;
    item.mesh = mesh_;
    item.X_WO = Eigen::Isometry3d(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
    item.instance = 1;
    renderer_->Render({item}, K_, X_WC, params_.light, out);
  }

  /// The camera at the elevation whose view has its median surface depth at the canonical
  /// depth (one correction step: the surface's depth offset barely changes with distance).
  Eigen::Isometry3d CanonicalCamera(double yaw_rad, double elevation_rad, sim::RenderOutput* out) {
    const double z_c = params_.templates.canonical_depth_m;
    double d = z_c + 0.5 * radius_;
    Eigen::Isometry3d X_WC = ViewCamera(centre_, elevation_rad, d);
    Render(yaw_rad, X_WC, out);
    const double median = MedianDepth(*out);
    if (median > 0.0) {
      d += z_c - median;
      X_WC = ViewCamera(centre_, elevation_rad, d);
    }
    return X_WC;
  }

  static double MedianDepth(const sim::RenderOutput& out) {
    std::vector<float> z;
    for (int r = 0; r < out.depth.rows; ++r) {
      const float* d = out.depth.ptr<float>(r);
      const std::uint16_t* id = out.instance.ptr<std::uint16_t>(r);
      for (int c = 0; c < out.depth.cols; ++c) {
        if (id[c] != 0 && d[c] > 0.0f) z.push_back(d[c]);
      }
    }
    if (z.empty()) return 0.0;
    std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
    return z[z.size() / 2];
  }

  const Eigen::Vector3d& centre() const { return centre_; }

 private:
  perception::CameraIntrinsics MakeK() const {
    const double f = params_.templates.canonical_focal_px;
    const double z_c = params_.templates.canonical_depth_m;
    // The bounding sphere seen from the nearest camera the canonical depth allows.
    const double near = std::max(0.2, z_c - radius_);
    int side = static_cast<int>(std::ceil(2.0 * radius_ * f / near)) + 2 * kRenderMarginPx;
    side += side % 2;
    return perception::CameraIntrinsics(side, side, f, f, 0.5 * (side - 1), 0.5 * (side - 1), 0.05,
                                        20.0);
  }

  const sim::CatalogEntry& entry_;
  const TrainingParams& params_;
  sim::Renderer* renderer_;
  Eigen::Vector3d size_;
  Eigen::Vector3d centre_;
  double radius_;
  perception::CameraIntrinsics K_;
  int mesh_ = -1;
};

cv::Mat MaskOf(const sim::RenderOutput& out) {
  cv::Mat mask;
  cv::compare(out.instance, 0, mask, cv::CMP_NE);
  return mask;
}

// Two renders show the same shape: silhouettes overlap almost wholly and the depth of the
// common pixels agrees to a millimetre (facets of a 36-sided lathe differ by less).
bool SameShape(const sim::RenderOutput& a, const sim::RenderOutput& b) {
  const cv::Mat ma = MaskOf(a), mb = MaskOf(b);
  cv::Mat both, either;
  cv::bitwise_and(ma, mb, both);
  cv::bitwise_or(ma, mb, either);
  const int n_both = cv::countNonZero(both), n_either = cv::countNonZero(either);
  if (n_either == 0 || n_both < 0.98 * n_either) return false;
  double sum = 0.0;
  for (int r = 0; r < both.rows; ++r) {
    const std::uint8_t* m = both.ptr<std::uint8_t>(r);
    const float* da = a.depth.ptr<float>(r);
    const float* db = b.depth.ptr<float>(r);
    for (int c = 0; c < both.cols; ++c) {
      if (m[c]) sum += std::abs(da[c] - db[c]);
    }
  }
  return sum / n_both < 0.001;
}

}  // namespace

void TrainingParams::Validate() const {
  const std::string w = "TrainingParams.";
  if (elevations_deg.empty()) throw std::invalid_argument(w + "elevations_deg must not be empty");
  for (double e : elevations_deg) {
    if (!(e > -80.0 && e < 89.0)) throw std::invalid_argument(w + "elevations_deg must be in (-80, 89)");
  }
  if (!(azimuth_step_deg > 0.5 && azimuth_step_deg <= 360.0)) {
    throw std::invalid_argument(w + "azimuth_step_deg must be in (0.5, 360]");
  }
  if (!(alternate_step_deg > 0.5 && alternate_step_deg <= 360.0)) {
    throw std::invalid_argument(w + "alternate_step_deg must be in (0.5, 360]");
  }
  if (!(light.intensity >= 0.0 && light.ambient >= 0.0)) {
    throw std::invalid_argument(w + "light intensity and ambient must be >= 0");
  }
  templates.Validate();
}

std::string TrainingParams::Describe() const {
  std::ostringstream s;
  s << kTrainingFormat << ";elevations=";
  for (double e : elevations_deg) s << Num(e) << ',';
  s << ";azimuth_step=" << Num(azimuth_step_deg) << ";alternate_step=" << Num(alternate_step_deg)
    << ";camera=" << camera << ";light=" << Num(light.direction_W.x()) << ','
    << Num(light.direction_W.y()) << ',' << Num(light.direction_W.z()) << ','
    << Num(light.intensity) << ',' << Num(light.ambient) << ',' << Num(light.colour_rgb.x()) << ','
    << Num(light.colour_rgb.y()) << ',' << Num(light.colour_rgb.z()) << ";types=";
  for (const auto& t : types) s << t << ',';
  s << ";templates=" << templates.Describe();
  return s.str();
}

namespace {

double Symmetry(ObjectRenderer* obj) {
  sim::RenderOutput ref, turned;
  const Eigen::Isometry3d X_WC = obj->CanonicalCamera(0.0, 20.0 * kDeg, &ref);
  obj->Render(0.0, X_WC, &ref);
  auto same_after = [&](double turn_deg) {
    obj->Render(turn_deg * kDeg, X_WC, &turned);
    return SameShape(ref, turned);
  };
  // Unchanged by turns that share no period: a body of revolution.
  if (same_after(7.0) && same_after(19.0) && same_after(31.0) && same_after(43.0)) return 0.0;
  for (double period : {60.0, 72.0, 90.0, 120.0, 180.0}) {
    if (same_after(period)) return period * kDeg;
  }
  return 2.0 * kPi;
}

}  // namespace

double ShapeSymmetry(const sim::CatalogEntry& entry, const TrainingParams& params,
                     sim::Renderer* renderer) {
  ObjectRenderer obj(entry, params, renderer);
  return Symmetry(&obj);
}

std::vector<perception::TemplateView> RenderTemplateViews(const sim::CatalogEntry& entry,
                                                          const TrainingParams& params,
                                                          sim::Renderer* renderer) {
  if (entry.parametric()) {
    throw std::invalid_argument("training: type '" + entry.type + "' has no fixed size");
  }
  params.Validate();
  ObjectRenderer obj(entry, params, renderer);
  const double symmetry = Symmetry(&obj);
  std::vector<double> azimuths;
  if (symmetry == 0.0) {
    azimuths.push_back(0.0);
  } else {
    for (double a = 0.0; a < symmetry - 1e-9; a += params.azimuth_step_deg * kDeg) {
      azimuths.push_back(a);
    }
  }
  // Turns that leave the shape but not the colours: the same template, more histograms.
  std::vector<double> turns;
  const double colour_step = symmetry == 0.0 ? params.alternate_step_deg * kDeg : symmetry;
  for (double t = colour_step; t < 2.0 * kPi - 1e-6; t += colour_step) turns.push_back(t);

  std::vector<perception::TemplateView> views;
  sim::RenderOutput out, alt;
  for (double elevation_deg : params.elevations_deg) {
    for (double azimuth : azimuths) {
      // The camera stays on -x like the robot's; the object turns instead.
      const double yaw = -azimuth;
      const Eigen::Isometry3d X_WC = obj.CanonicalCamera(yaw, elevation_deg * kDeg, &out);
      obj.Render(yaw, X_WC, &out);
      perception::TemplateView v;
      v.type = entry.type;
      v.colour = entry.colour.value_or("");
      v.size_m = *entry.size_m;
      v.K = obj.K();
      v.bgr = out.bgr.clone();
      v.depth = out.depth.clone();
      v.mask = MaskOf(out);
      v.X_CO = X_WC.inverse() * Eigen::Isometry3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
      v.shape_symmetry_rad = symmetry;
      for (double t : turns) {
        obj.Render(yaw + t, X_WC, &alt);
        v.alternates.push_back({alt.bgr.clone(), MaskOf(alt)});
      }
      views.push_back(std::move(v));
    }
  }
  return views;
}

std::string DefaultCacheDir() {
  if (const char* d = std::getenv("SCENECHECK_CACHE"); d != nullptr && *d != '\0') return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d != nullptr && *d != '\0') {
    return (fs::path(d) / "scenecheck").string();
  }
  if (const char* d = std::getenv("HOME"); d != nullptr && *d != '\0') {
    return (fs::path(d) / ".cache" / "scenecheck").string();
  }
  return (fs::temp_directory_path() / "scenecheck-cache").string();
}

namespace {

// The parameters as trained: the canonical focal length is the camera's.
TrainingParams Resolved(const TrainingParams& params) {
  TrainingParams p = params;
  p.templates.canonical_focal_px = sim::SensorPreset(p.camera).K.fx();
  return p;
}

}  // namespace

std::string CacheKey(const sim::Catalog& catalog, const TrainingParams& params) {
  const TrainingParams p = Resolved(params);
  Digest d;
  d.Add(p.Describe());
  for (const std::string& type : TrainedTypes(catalog, p)) {
    const sim::CatalogEntry& e = catalog.Get(type);
    d.Add(type);
    d.Add(e.colour.value_or(""));
    d.Add(Num(e.size_m->x()) + "," + Num(e.size_m->y()) + "," + Num(e.size_m->z()));
    d.Add(ReadBytes(e.mesh_path));
    // A textured mesh looks like its texture: that file is an input too.
    const sim::TriangleMesh mesh = sim::LoadMesh(e.mesh_path);
    if (mesh.texture) d.Add(std::to_string(mesh.texture->hash));
  }
  return d.Hex();
}

std::string CachePath(const std::string& cache_dir, const std::string& key) {
  return (fs::path(cache_dir) / ("templates-" + key + ".yml.gz")).string();
}

TrainedModel LoadOrTrain(const sim::Catalog& catalog, const TrainingParams& params,
                         const std::string& cache_dir, bool force,
                         const perception::MatchParams& match,
                         const std::function<void(const std::string&)>& log) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto say = [&](const std::string& s) {
    if (log) log(s);
  };
  const TrainingParams p = Resolved(params);
  p.Validate();
  const std::string key = CacheKey(catalog, p);
  const std::string path = CachePath(cache_dir, key);
  TrainedModel model;
  if (!force && fs::exists(path)) {
    try {
      auto r = std::make_unique<perception::Recogniser>(perception::Recogniser::Load(path, match));
      if (r->tag() == key) {
        model.recogniser = std::move(r);
        model.from_cache = true;
        model.path = path;
        model.seconds = seconds();
        return model;
      }
      say("template cache " + path + " holds another model; retraining");
    } catch (const std::exception& e) {
      say(std::string("template cache unreadable (") + e.what() + "); retraining");
    }
  }
  std::vector<perception::TemplateView> views;
  {
    const auto renderer = sim::MakeOsMesaRenderer();
    for (const std::string& type : TrainedTypes(catalog, p)) {
      std::vector<perception::TemplateView> v = RenderTemplateViews(catalog.Get(type), p, renderer.get());
      std::move(v.begin(), v.end(), std::back_inserter(views));
    }
  }
  model.views = static_cast<int>(views.size());
  model.recogniser = std::make_unique<perception::Recogniser>(
      perception::Recogniser::Train(views, p.templates, key, match));
  try {
    fs::create_directories(cache_dir);
    model.recogniser->Save(path);
    model.path = path;
  } catch (const std::exception& e) {
    say(std::string("template cache not written (") + e.what() + ")");
  }
  model.seconds = seconds();
  return model;
}

namespace {

// The process-wide recognition setup (see ProcessRecogniser).
struct ProcessState {
  std::mutex mutex;
  RecognitionConfig config;
  bool loaded = false;
  std::shared_ptr<const perception::Recogniser> recogniser;
};

ProcessState& State() {
  static ProcessState state;
  return state;
}

}  // namespace

void ConfigureRecognition(const RecognitionConfig& config) {
  ProcessState& s = State();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.config = config;
  s.loaded = false;
  s.recogniser.reset();
}

const RecognitionConfig& RecognitionConfiguration() { return State().config; }

std::shared_ptr<const perception::Recogniser> ProcessRecogniser() {
  ProcessState& s = State();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (s.loaded) return s.recogniser;
  if (s.config.enabled) {
    const sim::Catalog catalog = sim::Catalog::Load(
        s.config.catalog_path.empty() ? sim::Catalog::DefaultPath() : s.config.catalog_path);
    const std::string dir = s.config.cache_dir.empty() ? DefaultCacheDir() : s.config.cache_dir;
    TrainedModel m = LoadOrTrain(catalog, s.config.training, dir, false, {},
                                 [](const std::string& line) { std::cerr << "scenecheck: " << line << "\n"; });
    if (!m.from_cache) {
      std::cerr << "scenecheck: trained " << m.recogniser->num_templates() << " templates in "
                << std::fixed << std::setprecision(1) << m.seconds << " s"
                << (m.path.empty() ? std::string() : " (cached in " + m.path + ")") << "\n";
    }
    s.recogniser = std::move(m.recogniser);
  }
  s.loaded = true;
  return s.recogniser;
}

}  // namespace scenecheck::harness
