#include "scenecheck/harness/eval_realism.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "scenecheck/harness/stack_params.h"
#include "scenecheck/perception/pipeline.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/random.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/scene_grammar.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr int kPatch = 8;  // noise patches are kPatch x kPatch points

bool IsSupport(std::uint32_t label) { return label >= 1 && label <= 9; }
bool IsObject(std::uint32_t label) { return label >= 20; }

int HueBin(const std::array<std::uint8_t, 3>& rgb) {
  const int hi = std::max({rgb[0], rgb[1], rgb[2]}), lo = std::min({rgb[0], rgb[1], rgb[2]});
  if (hi < 0.15 * 255 || hi - lo < 0.2 * hi) return kHueBins - 1;  // grey
  const double d = hi - lo;
  double h = 0.0;
  if (hi == rgb[0])
    h = std::fmod((rgb[1] - rgb[2]) / d + 6.0, 6.0);
  else if (hi == rgb[1])
    h = (rgb[2] - rgb[0]) / d + 2.0;
  else
    h = (rgb[0] - rgb[1]) / d + 4.0;
  return std::min(11, static_cast<int>(h * 2.0));  // 60 degrees a unit: two bins each
}

// The RMS distance of a patch's points to their own best plane (its covariance's least
// eigenvalue), and their mean depth; false unless every point is support with a reading.
bool PatchNoise(const PcdCloud& c, int u0, int v0, double* rms_m, double* depth_m) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int v = v0; v < v0 + kPatch; ++v) {
    for (int u = u0; u < u0 + kPatch; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
      if (!IsSupport(c.label[i]) || !(c.xyz[i].z() > 0.0f)) return false;
      const Eigen::Vector3d p = c.xyz[i].cast<double>();
      mean += p;
      second += p * p.transpose();
    }
  }
  const double n = kPatch * kPatch;
  mean /= n;
  const Eigen::Matrix3d cov = second / n - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov, Eigen::EigenvaluesOnly);
  *rms_m = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  *depth_m = mean.z();
  return true;
}

}  // namespace

void CloudStats::Add(const PcdCloud& c) {
  points += static_cast<long long>(c.xyz.size());
  for (std::size_t i = 0; i < c.xyz.size(); ++i) {
    if (!(c.xyz[i].z() > 0.0f)) continue;
    ++valid;
    if (c.label.empty()) continue;
    if (IsObject(c.label[i])) ++object_hue[HueBin(c.rgb[i])];
    if (IsSupport(c.label[i])) ++support_hue[HueBin(c.rgb[i])];
  }
  if (c.label.empty()) return;
  for (int v = 0; v + kPatch <= c.height; v += kPatch) {
    for (int u = 0; u + kPatch <= c.width; u += kPatch) {
      double rms = 0.0, depth = 0.0;
      if (!PatchNoise(c, u, v, &rms, &depth)) continue;
      for (std::size_t b = 0; b + 1 < kNoiseBinEdgesM.size(); ++b) {
        if (depth >= kNoiseBinEdgesM[b] && depth < kNoiseBinEdgesM[b + 1])
          patch_rms_m[b].push_back(rms);
      }
    }
  }
}

double CloudStats::NoiseM(std::size_t bin) const {
  std::vector<double> v = patch_rms_m[bin];
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::array<double, kHueBins> Shares(const std::array<long long, kHueBins>& counts) {
  std::array<double, kHueBins> s{};
  long long total = 0;
  for (long long c : counts) total += c;
  for (int k = 0; k < kHueBins && total > 0; ++k) s[k] = static_cast<double>(counts[k]) / total;
  return s;
}

double Intersection(const std::array<long long, kHueBins>& a,
                    const std::array<long long, kHueBins>& b) {
  const auto sa = Shares(a), sb = Shares(b);
  double sum = 0.0;
  for (int k = 0; k < kHueBins; ++k) sum += std::min(sa[k], sb[k]);
  return sum;
}

double RealismSide::over_share() const {
  return segmentation.objects() > 0
             ? static_cast<double>(segmentation.over()) / segmentation.objects()
             : 0.0;
}
double RealismSide::under_share() const {
  return segmentation.objects() > 0
             ? static_cast<double>(segmentation.under_objects()) / segmentation.objects()
             : 0.0;
}
double RealismSide::found_share() const {
  return segmentation.objects() > 0
             ? static_cast<double>(segmentation.found()) / segmentation.objects()
             : 0.0;
}

namespace {

// --- Simulated mOSD-like scenes ---------------------------------------------------------

// The groups of mOSD's learn set, in its order: scenes 0-16 boxes, 17-24 stacked boxes,
// 25-32 occluded objects, 33-44 cylindric objects.
enum class MosdKind { kBoxes, kStacked, kOccluded, kCylinders };
MosdKind KindOf(int index) {
  const int i = index % 45;
  return i < 17   ? MosdKind::kBoxes
         : i < 25 ? MosdKind::kStacked
         : i < 33 ? MosdKind::kOccluded
                  : MosdKind::kCylinders;
}

const char* GroupName(MosdKind kind) {
  switch (kind) {
    case MosdKind::kBoxes: return "boxes";
    case MosdKind::kStacked: return "stacked";
    case MosdKind::kOccluded: return "occluded";
    case MosdKind::kCylinders: return "cylindric";
  }
  return "";
}

// Draws the objects of one scene around (cx, cy) on the table top at height top.
class MosdDrawer {
 public:
  MosdDrawer(sim::Rng* rng, double top, Eigen::Vector2d centre, const std::vector<Rgb>& palette)
      : rng_(*rng), top_(top), centre_(centre), palette_(palette) {}

  void Draw(MosdKind kind, std::vector<sim::ObjectDesc>* out) {
    out_ = out;
    if (kind == MosdKind::kBoxes)
      Row(rng_.UniformInt(2, 3));
    else if (kind == MosdKind::kStacked)
      Stacked();
    else if (kind == MosdKind::kOccluded)
      Occluded();
    else
      Cylinders();
  }

 private:
  sim::ObjectDesc Box(const Eigen::Vector3d& size, const Eigen::Vector2d& xy) {
    sim::ObjectDesc o;
    o.id = "o" + std::to_string(out_->size() + 2);
    o.type = "unknown_box";
    o.size_m = size;
    o.colour = PackagingColour();
    o.print = rng_.Uniform() < 0.8;  // most boxes on a table are printed packaging
    o.xyz_m = Eigen::Vector3d(xy.x(), xy.y(), top_);
    return o;
  }
  // A colour of the recordings' objects when there are any, else of common packaging.
  sim::Rgb PackagingColour() {
    static const std::vector<sim::Rgb> packaging = {
        {235, 230, 215}, {200, 40, 40},   {40, 90, 170},  {240, 200, 40}, {40, 140, 70},
        {30, 30, 35},    {245, 245, 245}, {160, 100, 60}, {230, 120, 30}};
    const std::vector<sim::Rgb>& colours = palette_.empty() ? packaging : palette_;
    return colours[static_cast<std::size_t>(
        rng_.UniformInt(0, static_cast<int>(colours.size()) - 1))];
  }
  Eigen::Vector3d BoxSize() {
    return {rng_.Uniform(0.06, 0.22), rng_.Uniform(0.05, 0.16), rng_.Uniform(0.05, 0.25)};
  }
  // Boxes side by side along y, 2-10 cm apart.
  void Row(int n) {
    std::vector<Eigen::Vector3d> sizes(n);
    double width = 0.0;
    std::vector<double> gaps(n, 0.0);
    for (int k = 0; k < n; ++k) {
      sizes[k] = BoxSize();
      gaps[k] = k == 0 ? 0.0 : rng_.Uniform(0.02, 0.10);
      width += sizes[k].y() + gaps[k];
    }
    double y = centre_.y() - 0.5 * width;
    for (int k = 0; k < n; ++k) {
      y += gaps[k];
      out_->push_back(
          Box(sizes[k], {centre_.x() + rng_.Uniform(-0.03, 0.03), y + 0.5 * sizes[k].y()}));
      y += sizes[k].y();
    }
  }
  // A box on a box, sometimes a third on top, and a box beside them.
  void Stacked() {
    const Eigen::Vector3d base(rng_.Uniform(0.12, 0.24), rng_.Uniform(0.10, 0.18),
                               rng_.Uniform(0.05, 0.15));
    out_->push_back(Box(base, centre_));
    const std::string under = out_->back().id;
    sim::ObjectDesc top =
        Box({rng_.Uniform(0.06, base.x()), rng_.Uniform(0.05, base.y()), rng_.Uniform(0.04, 0.15)},
            centre_);
    top.xyz_m.reset();
    top.on = under;
    top.offset_m = {rng_.Uniform(-0.3, 0.3) * (base.x() - top.size_m->x()),
                    rng_.Uniform(-0.3, 0.3) * (base.y() - top.size_m->y())};
    out_->push_back(top);
    if (rng_.Uniform() < 0.3 && top.size_m->x() > 0.08 && top.size_m->y() > 0.07) {
      sim::ObjectDesc third = Box({rng_.Uniform(0.05, top.size_m->x()),
                                   rng_.Uniform(0.04, top.size_m->y()), rng_.Uniform(0.03, 0.1)},
                                  centre_);
      third.xyz_m.reset();
      third.on = top.id;
      out_->push_back(third);
    }
    if (rng_.Uniform() < 0.5)
      out_->push_back(Box(BoxSize(), centre_ + Eigen::Vector2d(0.0, 0.5 * base.y() + 0.13)));
  }
  // A tall, narrow box in front of a wider, lower object, which it hides in part: where
  // it hides a whole band of it, the camera sees the object in two parts.
  void Occluded() {
    const Eigen::Vector3d front(rng_.Uniform(0.05, 0.1), rng_.Uniform(0.05, 0.12),
                                rng_.Uniform(0.15, 0.28));
    out_->push_back(Box(front, centre_ - Eigen::Vector2d(0.1, 0.0)));
    const Eigen::Vector2d behind = centre_ + Eigen::Vector2d(0.1, rng_.Uniform(-0.05, 0.05));
    if (rng_.Uniform() < 0.6) {
      out_->push_back(
          Box({rng_.Uniform(0.06, 0.14), rng_.Uniform(0.16, 0.3), rng_.Uniform(0.05, 0.15)}, behind));
    } else {
      out_->push_back(Cylinder(behind));
    }
  }
  sim::ObjectDesc Cylinder(const Eigen::Vector2d& xy) {
    sim::ObjectDesc o;
    o.id = "o" + std::to_string(out_->size() + 2);
    o.type = "unknown_cylinder";
    const double d = rng_.Uniform(0.05, 0.16);  // mugs and cans to bowls and pots
    o.size_m = Eigen::Vector3d(d, d, rng_.Uniform(0.05, 0.2));
    o.colour = PackagingColour();
    if (rng_.Uniform() < 0.4) o.gloss = rng_.Uniform(0.2, 0.6);  // cans and mugs shine
    o.xyz_m = Eigen::Vector3d(xy.x(), xy.y(), top_);
    return o;
  }
  // Two to five cans, cups and bowls standing apart (3-12 cm between them), in an area
  // of 35 x 45 cm, as mOSD's cylindric scenes stand.
  void Cylinders() {
    const int n = rng_.UniformInt(2, 5);
    std::vector<sim::ObjectDesc> placed;
    for (int attempt = 0; attempt < 200 && static_cast<int>(placed.size()) < n; ++attempt) {
      sim::ObjectDesc c = Cylinder(centre_ + Eigen::Vector2d(rng_.Uniform(-0.175, 0.175),
                                                             rng_.Uniform(-0.225, 0.225)));
      const double gap = rng_.Uniform(0.03, 0.12);
      bool apart = true;
      for (const sim::ObjectDesc& o : placed) {
        const double reach = 0.5 * (o.size_m->x() + c.size_m->x()) + gap;
        apart = apart && (o.xyz_m->head<2>() - c.xyz_m->head<2>()).norm() > reach;
      }
      if (!apart) continue;
      c.id = "o" + std::to_string(out_->size() + 2);
      out_->push_back(c);
      placed.push_back(c);
    }
  }

  sim::Rng& rng_;
  double top_;
  Eigen::Vector2d centre_;
  const std::vector<Rgb>& palette_;
  std::vector<sim::ObjectDesc>* out_ = nullptr;
};

sim::SceneDescription MosdScene(std::uint64_t seed, int index, const MosdCamera& camera,
                                const std::string& sensor) {
  const double above_m = camera.above_support_m, pitch_deg = camera.pitch_deg;
  sim::Rng rng(sim::SeedFor(seed, index, sim::RandomPurpose::kSceneLayout));
  sim::SceneDescription s;
  s.name = "mosd_like_" + std::to_string(index);
  s.path = s.name;
  s.seed = sim::SeedFor(seed, index, sim::RandomPurpose::kSceneLayout);
  sim::TableDesc table;
  table.size_m = {1.2, 1.0, 0.72};
  table.xyz_m = {1.4, 0.0, 0.0};
  s.table = table;
  const Eigen::Vector2d centre(rng.Uniform(1.1, 1.35), rng.Uniform(-0.1, 0.1));
  MosdDrawer(&rng, table.top_z(), centre, camera.object_palette).Draw(KindOf(index), &s.objects);
  // The camera looks at the objects from the fitted height and pitch.
  s.robot.camera = sensor;
  s.robot.sensor = sim::SensorPreset(sensor);
  s.robot.mount_xyz_m = {0.0, 0.0, table.top_z() + above_m};
  s.robot.mount_pitch_rad = pitch_deg * kDegToRad;
  s.robot.base_xy_m = {centre.x() - above_m / std::tan(pitch_deg * kDegToRad), centre.y()};
  sim::LookParams looks;
  looks.textured_share = 1.0;
  looks.room_share = 0.0;   // cropped away, as mOSD crops walls
  looks.print_share = 0.0;  // the drawer prints the boxes
  looks.gloss_share = 0.0;
  sim::DrawLooks(looks, s.seed, &s);
  if (camera.table_rgb) s.table->surface = {sim::SurfaceKind::kLaminate, *camera.table_rgb};
  return s;
}

// Pixels of each object instance, split into its connected parts (8-connected, 30 or
// more pixels), as mOSD labels the parts of an occluded object apart: 10k + j.
std::vector<std::uint32_t> PartLabels(const cv::Mat& instance, const cv::Mat& depth) {
  std::vector<std::uint32_t> label(instance.total(), 0);
  double max_id = 0.0;
  cv::minMaxLoc(instance, nullptr, &max_id);
  for (int id = 1; id <= static_cast<int>(max_id); ++id) {
    const cv::Mat mask = (instance == id) & (depth > 0.0f);
    cv::Mat parts, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, parts, stats, centroids, 8);
    std::vector<std::pair<int, int>> by_size;  // (-area, component)
    for (int c = 1; c < n; ++c) {
      if (stats.at<int>(c, cv::CC_STAT_AREA) >= 30)
        by_size.push_back({-stats.at<int>(c, cv::CC_STAT_AREA), c});
    }
    std::sort(by_size.begin(), by_size.end());
    for (std::size_t j = 0; j < by_size.size() && j < 10; ++j) {
      const int c = by_size[j].second;
      for (int v = 0; v < parts.rows; ++v) {
        const int* row = parts.ptr<int>(v);
        for (int u = 0; u < parts.cols; ++u) {
          if (row[u] == c) label[static_cast<std::size_t>(v) * parts.cols + u] = 10u * (id + 1) + j;
        }
      }
    }
  }
  return label;
}

}  // namespace

PcdCloud SimulatedMosdCloud(std::uint64_t seed, int index, const MosdCamera& view,
                            const std::string& sensor) {
  sim::RgbdCamera camera(sim::SensorPreset(sensor), sim::MakeOsMesaRenderer());
  return SimulatedMosdCloud(seed, index, view, sensor, &camera);
}

PcdCloud SimulatedMosdCloud(std::uint64_t seed, int index, const MosdCamera& view,
                            const std::string& sensor, sim::RgbdCamera* camera) {
  static const sim::Catalog catalog = sim::Catalog::Load(sim::Catalog::DefaultPath());
  sim::SceneDescription scene = MosdScene(seed, index, view, sensor);
  sim::ValidateScene(scene, catalog);
  sim::World world(scene, catalog);
  world.Settle();
  camera->SetLight(scene.light);
  sim::CapturedFrame f;
  camera->Capture(world, 0, &f);
  const perception::CameraIntrinsics& K = *f.K;
  const std::vector<std::uint32_t> parts = PartLabels(f.images.instance, f.images.depth);
  PcdCloud c;
  c.width = K.width();
  c.height = K.height();
  c.has_colour = true;
  const double top = scene.table->top_z();
  const Eigen::Vector2d lo = scene.table->xyz_m.head<2>() - 0.5 * scene.table->size_m.head<2>();
  const Eigen::Vector2d hi = lo + scene.table->size_m.head<2>();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
      const float z = f.images.depth.at<float>(v, u);
      const cv::Vec3b bgr = f.images.bgr.at<cv::Vec3b>(v, u);
      c.rgb.push_back({bgr[2], bgr[1], bgr[0]});
      std::uint32_t label = parts[i];
      const Eigen::Vector3d p_C = K.Backproject(u, v, z);
      if (label == 0 && z > 0.0f) {
        // The table top only: mOSD's clouds are cropped to it and what stands on it.
        const Eigen::Vector3d p_W = f.X_WC * p_C;
        const bool on_top = std::abs(p_W.z() - top) < 0.02 &&
                            (p_W.head<2>().array() >= lo.array()).all() &&
                            (p_W.head<2>().array() <= hi.array()).all();
        if (on_top) label = 1;
      }
      const bool keep = z > 0.0f && label != 0;
      c.xyz.push_back(keep ? p_C.cast<float>() : Eigen::Vector3f(nan, nan, nan));
      c.label.push_back(keep ? label : 0);
      c.valid += keep;
    }
  }
  return c;
}

namespace {

Rgb MedianColour(std::array<std::vector<std::uint8_t>, 3>* channels) {
  Rgb rgb{};
  for (int k = 0; k < 3; ++k) {
    auto& v = (*channels)[k];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    rgb[k] = v[v.size() / 2];
  }
  return rgb;
}

// The colours the recordings show, gathered cloud by cloud: the median of the support's
// points (every 7th), and of each labelled object's (objects of 200 points or more).
class ColourFit {
 public:
  void Add(const PcdCloud& c) {
    if (c.label.empty()) return;
    std::map<std::uint32_t, std::array<std::vector<std::uint8_t>, 3>> objects;
    for (std::size_t i = 0; i < c.xyz.size(); ++i) {
      if (!(c.xyz[i].z() > 0.0f)) continue;
      auto* channels = IsSupport(c.label[i])  ? (i % 7 == 0 ? &support_ : nullptr)
                       : IsObject(c.label[i]) ? &objects[c.label[i] / 10]
                                              : nullptr;
      if (channels == nullptr) continue;
      for (int k = 0; k < 3; ++k) (*channels)[k].push_back(c.rgb[i][k]);
    }
    for (auto& [k, channels] : objects) {
      if (channels[0].size() >= 200) palette_.push_back(MedianColour(&channels));
    }
  }
  void Into(MosdCamera* view) {
    view->object_palette = palette_;
    if (!support_[0].empty()) view->table_rgb = MedianColour(&support_);
  }

 private:
  std::array<std::vector<std::uint8_t>, 3> support_;
  std::vector<Rgb> palette_;
};

}  // namespace

std::string MosdGroupOf(const std::string& name) {
  const std::string stem = fs::path(name).stem().string();
  for (const std::string prefix : {"learn", "sim_"}) {
    if (stem.rfind(prefix, 0) != 0 || stem.size() == prefix.size()) continue;
    const std::string digits = stem.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 6) return "";
    return GroupName(KindOf(std::stoi(digits)));
  }
  return "";
}

RealismReport EvalRealism(const RealismOptions& options) {
  StackConfig config;
  for (const std::string& s : options.settings) SetParam(&config, s);
  perception::Pipeline pipeline(config.Perception());
  SegmentationEvalOptions seg;
  seg.merge_parts = options.merge_parts;
  seg.facts = false;
  if (!options.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.out_dir, ec);
    if (ec)
      throw std::runtime_error(options.out_dir + ": cannot create output folder: " + ec.message());
  }
  RealismReport report;
  std::vector<double> drops, pitches;
  ColourFit colours;
  int index = 0;
  for (const std::string& file : PcdFilesIn(options.real_path)) {
    const PcdCloud cloud = ReadPcd(file);
    report.real.stats.Add(cloud);
    colours.Add(cloud);
    SegmentationScene scene = ScoreCloud(cloud, file, seg, &pipeline, index++);
    if (scene.pose_found && !scene.support_is_floor) {
      drops.push_back(scene.drop_m);
      pitches.push_back(scene.tilt_deg);
    }
    report.real.segmentation.scenes.push_back(std::move(scene));
  }
  report.real_frames = index;
  auto median = [](std::vector<double> v, double fallback) {
    if (v.empty()) return fallback;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  report.view.above_support_m = median(drops, 0.6);
  report.view.pitch_deg = median(pitches, 45.0);
  colours.Into(&report.view);
  // One camera for every simulated scene: its renderer, shaders and meshes are made once.
  sim::RgbdCamera camera(sim::SensorPreset(options.sensor), sim::MakeOsMesaRenderer());
  for (int i = 0; i < options.sim_scenes; ++i) {
    const PcdCloud cloud = SimulatedMosdCloud(options.seed, i, report.view, options.sensor, &camera);
    const std::string name = "sim_" + std::to_string(i);
    if (!options.out_dir.empty())
      WritePcd((fs::path(options.out_dir) / (name + ".pcd")).string(), cloud);
    report.sim.stats.Add(cloud);
    report.sim.segmentation.scenes.push_back(ScoreCloud(cloud, name, seg, &pipeline, index++));
  }
  return report;
}

std::string ToJson(const RealismReport& r) {
  auto side = [](const RealismSide& s) {
    nlohmann::json noise = nlohmann::json::array();
    for (std::size_t b = 0; b + 1 < kNoiseBinEdgesM.size(); ++b) {
      noise.push_back({{"from_m", kNoiseBinEdgesM[b]},
                       {"to_m", kNoiseBinEdgesM[b + 1]},
                       {"patches", s.stats.patch_rms_m[b].size()},
                       {"rms_m", s.stats.NoiseM(b)}});
    }
    return nlohmann::json{{"frames", s.segmentation.scenes.size()},
                          {"valid_share", s.stats.ValidShare()},
                          {"depth_noise", noise},
                          {"object_hue", Shares(s.stats.object_hue)},
                          {"support_hue", Shares(s.stats.support_hue)},
                          {"objects", s.segmentation.objects()},
                          {"found_share", s.found_share()},
                          {"over_share", s.over_share()},
                          {"under_share", s.under_share()},
                          {"spurious", s.segmentation.spurious()},
                          {"segments", s.segmentation.segments()}};
  };
  nlohmann::json doc{
      {"real", side(r.real)},
      {"sim", side(r.sim)},
      {"camera_above_support_m", r.view.above_support_m},
      {"camera_pitch_deg", r.view.pitch_deg},
      {"table_rgb", r.view.table_rgb ? nlohmann::json(*r.view.table_rgb) : nlohmann::json()},
      {"object_colours", r.view.object_palette.size()},
      {"object_hue_intersection", Intersection(r.real.stats.object_hue, r.sim.stats.object_hue)},
      {"support_hue_intersection",
       Intersection(r.real.stats.support_hue, r.sim.stats.support_hue)}};
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
