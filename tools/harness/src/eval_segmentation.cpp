#include "scenecheck/harness/eval_segmentation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "matching.h"
#include "scenecheck/harness/interpret.h"
#include "scenecheck/harness/pcd.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/harness/stack_params.h"
#include "scenecheck/kb/relations.h"
#include "scenecheck/perception/camera_pose.h"
#include "scenecheck/perception/pipeline.h"
#include "in_order.h"
#include "frame_record.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;

// mOSD labels: 10k..10k+9 are parts of object k (k >= 2); anything else is no object (0).
int ObjectOf(std::uint32_t label, bool merge_parts) {
  if (label < 20) return 0;
  return static_cast<int>(merge_parts ? label / 10 : label);
}

// Each pixel's segment (index), -1 for none: in its region and its box, the smallest box.
std::vector<int> SegmentPixels(const perception::RgbdFrame& frame,
                               const std::vector<perception::Detection>& segments) {
  const int w = frame.K().width(), h = frame.K().height();
  std::vector<int> owner(static_cast<std::size_t>(w) * h, -1);
  std::vector<double> volume(owner.size(), 0.0);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const perception::Detection& d = segments[s];
    const cv::Rect roi = d.roi & cv::Rect(0, 0, w, h);
    const double vol = d.box_W.size_m.prod();
    for (int v = roi.y; v < roi.y + roi.height; ++v) {
      for (int u = roi.x; u < roi.x + roi.width; ++u) {
        const float z = frame.depth().at<float>(v, u);
        if (!(z > 0.0f)) continue;
        const Eigen::Vector3d p_W = frame.X_WC() * frame.K().Backproject(u, v, z);
        if (p_W.z() < d.box_W.bottom_z() + 0.005 || !d.box_W.Contains(p_W, 0.01)) continue;
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        if (owner[i] < 0 || vol < volume[i]) {
          owner[i] = static_cast<int>(s);
          volume[i] = vol;
        }
      }
    }
  }
  return owner;
}

// Scores one labelled frame's segments.
void Score(const PcdCloud& cloud, const perception::RgbdFrame& frame, const std::vector<int>& owner,
           int n_segments, const SegmentationEvalOptions& options, SegmentationScene* scene) {
  const double part_share = options.part_share;
  std::map<int, int> object_points;           // object -> points in range
  std::map<std::pair<int, int>, int> shared;  // (segment, object) -> points
  std::vector<int> segment_points(n_segments, 0);
  for (std::size_t i = 0; i < owner.size(); ++i) {
    if (!(frame.depth().at<float>(static_cast<int>(i / cloud.width),
                                  static_cast<int>(i % cloud.width)) > 0.0f)) {
      continue;
    }
    const int k = ObjectOf(cloud.label[i], options.merge_parts);
    if (k > 0) ++object_points[k];
    if (owner[i] < 0) continue;
    ++segment_points[owner[i]];
    if (k > 0) ++shared[{owner[i], k}];
  }
  scene->segments = n_segments;
  double share_sum = 0.0;
  for (const auto& [k, n] : object_points) {
    ++scene->objects;
    int best = 0, best_segment = -1, parts = 0;
    for (int s = 0; s < n_segments; ++s) {
      const auto it = shared.find({s, k});
      const int c = it == shared.end() ? 0 : it->second;
      if (c >= part_share * n) ++parts;
      if (c > best) {
        best = c;
        best_segment = s;
      }
    }
    const double share = static_cast<double>(best) / n;
    share_sum += share;
    if (share >= 0.5 && best_segment >= 0 && 2 * best >= segment_points[best_segment]) {
      ++scene->found;
    }
    if (parts >= 2) ++scene->over;
  }
  scene->mean_share = scene->objects > 0 ? share_sum / scene->objects : 0.0;
  std::set<int> merged;  // objects a segment holds together with another
  for (int s = 0; s < n_segments; ++s) {
    int on_objects = 0;
    std::vector<int> holds;
    for (const auto& [k, n] : object_points) {
      const auto it = shared.find({s, k});
      const int c = it == shared.end() ? 0 : it->second;
      on_objects += c;
      if (c >= part_share * n) holds.push_back(k);
    }
    if (holds.size() >= 2) {
      ++scene->under;
      merged.insert(holds.begin(), holds.end());
    }
    if (2 * on_objects < segment_points[s]) ++scene->spurious;
  }
  scene->under_objects = static_cast<int>(merged.size());
}

// Quantile q of v (sorts it).
double Quantile(std::vector<double>& v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

// The gravity-aligned box of a labelled object's seen points: the yaw of the smallest
// footprint (1-99 % quantiles, 2 degree steps over a quarter turn), from the lowest to
// the highest point seen.
perception::OrientedBox BoxOfPoints(const std::vector<Eigen::Vector3d>& pts) {
  constexpr double kPi = 3.14159265358979323846;
  perception::OrientedBox best;
  double best_area = std::numeric_limits<double>::infinity();
  std::vector<double> a(pts.size()), b(pts.size()), z(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) z[i] = pts[i].z();
  const double top = Quantile(z, 0.99);
  const double bottom = Quantile(z, 0.01);
  for (int step = 0; step < 45; ++step) {
    const double yaw = step * kPi / 90.0, c = std::cos(yaw), s = std::sin(yaw);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      a[i] = c * pts[i].x() + s * pts[i].y();
      b[i] = -s * pts[i].x() + c * pts[i].y();
    }
    const double a0 = Quantile(a, 0.01), a1 = Quantile(a, 0.99);
    const double b0 = Quantile(b, 0.01), b1 = Quantile(b, 0.99);
    const double area = (a1 - a0) * (b1 - b0);
    if (area >= best_area) continue;
    best_area = area;
    const double ma = 0.5 * (a0 + a1), mb = 0.5 * (b0 + b1);
    best.yaw_rad = yaw;
    best.size_m = Eigen::Vector3d(a1 - a0, b1 - b0, top - bottom);
    best.center_W = Eigen::Vector3d(c * ma - s * mb, s * ma + c * mb, 0.5 * (top + bottom));
  }
  return best;
}

// Solids rest on something: a camera sees an object's top and sides, not its bottom, so
// each box reaches down to the highest surface beneath it, the support or the top of an
// object under its footprint (one whose top is below the object's lowest seen point, with
// 2 cm for noise). Lowest objects first.
void RestOnWhatIsBeneath(double support_z, std::vector<kb::ObjectBelief>* objects) {
  std::sort(objects->begin(), objects->end(),
            [](const kb::ObjectBelief& a, const kb::ObjectBelief& b) {
              return a.box_W.bottom_z() < b.box_W.bottom_z();
            });
  auto overlaps = [](const perception::OrientedBox& a, const perception::OrientedBox& b) {
    // Footprints as their corners' axis-aligned bounds, shrunk by 1 cm: overlap in x and y.
    Eigen::Vector2d lo_a(1e9, 1e9), hi_a(-1e9, -1e9), lo_b = lo_a, hi_b = hi_a;
    for (const Eigen::Vector2d& c : a.FootprintCorners()) {
      lo_a = lo_a.cwiseMin(c);
      hi_a = hi_a.cwiseMax(c);
    }
    for (const Eigen::Vector2d& c : b.FootprintCorners()) {
      lo_b = lo_b.cwiseMin(c);
      hi_b = hi_b.cwiseMax(c);
    }
    return (hi_a.array() - 0.01 > lo_b.array()).all() && (hi_b.array() - 0.01 > lo_a.array()).all();
  };
  for (std::size_t i = 0; i < objects->size(); ++i) {
    perception::OrientedBox& box = (*objects)[i].box_W;
    double beneath = support_z;
    for (std::size_t j = 0; j < i; ++j) {
      const perception::OrientedBox& other = (*objects)[j].box_W;
      if (other.top_z() <= box.bottom_z() + 0.02 && overlaps(box, other)) {
        beneath = std::max(beneath, other.top_z());
      }
    }
    const double top = box.top_z();
    box.size_m.z() = top - beneath;
    box.center_W.z() = 0.5 * (top + beneath);
  }
}

// The labelled scene as the KB would believe it if perception were perfect: one belief
// per object (label 10k..10k+9, parts merged), the support plane from the support's points.
void LabelledWorld(const PcdCloud& cloud, const perception::RgbdFrame& frame,
                   std::vector<kb::ObjectBelief>* objects,
                   std::vector<perception::SupportPlane>* planes,
                   std::vector<sim::ObjectState>* states) {
  std::map<int, std::vector<Eigen::Vector3d>> points;
  std::vector<double> support_z;
  std::vector<cv::Point2f> support_xy;
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < cloud.width; ++u) {
      const float d = frame.depth().at<float>(v, u);
      if (!(d > 0.0f)) continue;
      const std::uint32_t label = cloud.label[static_cast<std::size_t>(v) * cloud.width + u];
      const Eigen::Vector3d p_W = frame.X_WC() * frame.K().Backproject(u, v, d);
      if (label >= 1 && label <= 9) {
        support_z.push_back(p_W.z());
        support_xy.emplace_back(static_cast<float>(p_W.x()), static_cast<float>(p_W.y()));
      } else if (label >= 20) {
        points[static_cast<int>(label / 10)].push_back(p_W);
      }
    }
  }
  const double table_z = support_z.empty() ? 0.0 : Quantile(support_z, 0.5);
  if (!support_xy.empty()) {
    perception::SupportPlane plane;
    plane.d = -table_z;
    std::vector<cv::Point2f> hull;
    cv::convexHull(support_xy, hull);
    for (const cv::Point2f& p : hull) plane.hull_W.emplace_back(p.x, p.y);
    plane.inliers = static_cast<int>(support_z.size());
    planes->push_back(plane);
  }
  for (const auto& [k, pts] : points) {
    if (pts.size() < 50) continue;  // a sliver, not an object anyone could see
    kb::ObjectBelief b;
    b.id = k;
    b.confidence = 1.0;
    b.box_W = BoxOfPoints(pts);
    objects->push_back(b);
  }
  RestOnWhatIsBeneath(table_z, objects);
  for (const kb::ObjectBelief& b : *objects) {
    sim::ObjectState s;
    const int k = b.id;
    s.id = "o" + std::to_string(k);
    s.size_m = b.box_W.size_m;
    s.p_W_center = b.box_W.center_W;
    states->push_back(s);
  }
}

// Counts one predicate's frame-facts.
void CountFacts(const std::vector<std::string>& truth, const std::vector<std::string>& belief,
                const std::string& predicate, FactCounts* c) {
  auto of = [&](const std::vector<std::string>& facts) {
    std::set<std::string> out;
    for (const std::string& f : facts) {
      if (f.rfind(predicate + "(", 0) == 0) out.insert(f);
    }
    return out;
  };
  const std::set<std::string> t = of(truth), b = of(belief);
  for (const std::string& f : b) (t.count(f) ? c->tp : c->fp)++;
  for (const std::string& f : t) c->fn += b.count(f) == 0;
}

// The stack's facts on the frame against the labelled objects' facts.
void ScoreFacts(const PcdCloud& cloud, const perception::RgbdFrame& frame,
                const SegmentationEvalOptions& options, SegmentationScene* scene) {
  std::vector<kb::ObjectBelief> labelled;
  std::vector<perception::SupportPlane> planes;
  std::vector<sim::ObjectState> states;
  LabelledWorld(cloud, frame, &labelled, &planes, &states);
  StackContext context;
  context.scene = scene->file;
  context.recognition = options.recognition;
  context.settings = options.settings;
  for (const std::string& s : options.settings) SetParam(&context.config, s);
  const kb::Relations truth = kb::ComputeRelations(labelled, planes, context.config.rel);
  scene->true_facts = kb::ToFacts(truth, [](int k) { return "o" + std::to_string(k); });

  const std::unique_ptr<Stack> stack_owner = MakeProcessStack(context);
  Stack& stack = *stack_owner;
  for (int r = 0; r < kSingleFrameRepeat; ++r) {
    stack.Update(
        perception::RgbdFrame(frame.rgb(), frame.depth(), frame.K(), frame.X_WC(), r / 30.0, r),
        kb::GripperState{});
  }
  const Naming naming(stack.believed(), states);
  scene->believed_facts = kb::ToFacts(stack.relations(), naming.AsFunction());
  CountFacts(scene->true_facts, scene->believed_facts, "on", &scene->on);
  CountFacts(scene->true_facts, scene->believed_facts, "on_table", &scene->on_table);
  CountFacts(scene->true_facts, scene->believed_facts, "clear", &scene->clear);
}

// One predicate's counts over all scenes.
FactCounts Total(const std::vector<SegmentationScene>& scenes, FactCounts SegmentationScene::*of) {
  FactCounts c;
  for (const SegmentationScene& s : scenes) {
    c.tp += (s.*of).tp;
    c.fp += (s.*of).fp;
    c.fn += (s.*of).fn;
  }
  return c;
}

// The segments over the dimmed colour image, each in a colour of its own, and the
// labelled objects' outlines in white.
cv::Mat DrawSegments(const PcdCloud& cloud, const perception::RgbdFrame& frame,
                     const std::vector<int>& owner, bool merge_parts) {
  static const cv::Vec3b kColours[] = {{60, 60, 255}, {60, 255, 60},  {255, 80, 60},
                                       {0, 220, 255}, {255, 0, 220},  {255, 255, 0},
                                       {0, 140, 255}, {160, 60, 255}, {140, 255, 140}};
  cv::Mat out = frame.rgb() * 0.5;
  const int w = cloud.width;
  for (int v = 0; v < cloud.height; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      cv::Vec3b& px = out.at<cv::Vec3b>(v, u);
      if (owner[i] >= 0) px = 0.5 * px + 0.5 * kColours[owner[i] % 9];
      const int k = ObjectOf(cloud.label[i], merge_parts);
      const bool edge = (u + 1 < w && ObjectOf(cloud.label[i + 1], merge_parts) != k) ||
                        (v + 1 < cloud.height && ObjectOf(cloud.label[i + w], merge_parts) != k);
      if (edge) px = cv::Vec3b(255, 255, 255);
    }
  }
  return out;
}

template <typename F>
int Sum(const std::vector<SegmentationScene>& scenes, F f) {
  int n = 0;
  for (const SegmentationScene& s : scenes) n += f(s);
  return n;
}

}  // namespace

int SegmentationReport::objects() const {
  return Sum(scenes, [](auto& s) { return s.objects; });
}
int SegmentationReport::under_objects() const {
  return Sum(scenes, [](auto& s) { return s.under_objects; });
}
int SegmentationReport::found() const {
  return Sum(scenes, [](auto& s) { return s.found; });
}
int SegmentationReport::over() const {
  return Sum(scenes, [](auto& s) { return s.over; });
}
int SegmentationReport::under() const {
  return Sum(scenes, [](auto& s) { return s.under; });
}
int SegmentationReport::spurious() const {
  return Sum(scenes, [](auto& s) { return s.spurious; });
}
int SegmentationReport::segments() const {
  return Sum(scenes, [](auto& s) { return s.segments; });
}
FactCounts SegmentationReport::on() const { return Total(scenes, &SegmentationScene::on); }
FactCounts SegmentationReport::on_table() const {
  return Total(scenes, &SegmentationScene::on_table);
}
FactCounts SegmentationReport::clear() const { return Total(scenes, &SegmentationScene::clear); }

SegmentationScene ScoreCloud(const PcdCloud& cloud, const std::string& file,
                             const SegmentationEvalOptions& options, perception::Pipeline* pipeline,
                             int index) {
  if (cloud.label.empty()) throw std::runtime_error(file + ": no label field to score against");
  perception::CameraPoseParams pose_params;
  pose_params.camera_height_m = options.camera_height_m;
  const perception::CameraIntrinsics K =
      IntrinsicsOf(cloud, options.min_range_m, options.max_range_m, file);
  SegmentationScene scene;
  scene.file = file;
  perception::RgbdFrame frame = FrameOf(cloud, K, Eigen::Isometry3d::Identity(), 0.0, index);
  // Readings outside the sensor's range are none (as a driver would report them).
  cv::Mat depth = frame.depth().clone();
  depth.setTo(0.0f, (depth < options.min_range_m) | (depth > options.max_range_m));
  const auto pose = perception::EstimateCameraPose(depth, K, pose_params);
  if (pose) {
    scene.pose_found = true;
    scene.drop_m = pose->drop_m;
    scene.tilt_deg = pose->tilt_rad * 180.0 / 3.14159265358979323846;
    scene.support_is_floor = pose->support_is_floor;
  }
  frame = perception::RgbdFrame(frame.rgb(), depth, K,
                                pose ? pose->X_WC : Eigen::Isometry3d::Identity(), 0.0, index);
  const auto t0 = std::chrono::steady_clock::now();
  const perception::PipelineResult r = pipeline->Run(frame);
  scene.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const std::vector<int> owner = SegmentPixels(frame, r.segments);
  Score(cloud, frame, owner, static_cast<int>(r.segments.size()), options, &scene);
  if (!options.out_dir.empty()) {
    WritePng((fs::path(options.out_dir) / (fs::path(file).stem().string() + ".png")).string(),
             DrawSegments(cloud, frame, owner, options.merge_parts));
  }
  if (options.facts && pose) ScoreFacts(cloud, frame, options, &scene);
  return scene;
}

SegmentationReport EvalSegmentation(const SegmentationEvalOptions& options,
                                    const std::function<void(const SegmentationScene&)>& on_scene) {
  StackConfig config;
  for (const std::string& s : options.settings) SetParam(&config, s);
  perception::Pipeline pipeline(config.Perception());  // segmentation: no recogniser
  if (!options.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.out_dir, ec);
    if (ec)
      throw std::runtime_error(options.out_dir + ": cannot create output folder: " + ec.message());
  }
  if (options.jobs < 1 || options.jobs > 64) {
    throw std::invalid_argument("segmentation: --jobs must be in [1, 64], got " +
                                std::to_string(options.jobs));
  }
  SegmentationReport report;
  // The recordings are independent: read and scored on options.jobs threads (a pipeline
  // each), taken in order, so that the report is the same for any number of jobs (but
  // the times per frame).
  const std::vector<std::string> files = PcdFilesIn(options.path);
  const std::function<SegmentationScene(int)> work = [&](int i) {
    const std::string& file = files[static_cast<std::size_t>(i)];
    if (options.jobs <= 1) return ScoreCloud(ReadPcd(file), file, options, &pipeline, i);
    perception::Pipeline own(config.Perception());
    return ScoreCloud(ReadPcd(file), file, options, &own, i);
  };
  const std::function<void(int, SegmentationScene&)> take = [&](int, SegmentationScene& scene) {
    if (on_scene) on_scene(scene);
    report.scenes.push_back(std::move(scene));
  };
  RunInOrder(static_cast<int>(files.size()), options.jobs, work, take);
  return report;
}

std::string ToJson(const SegmentationReport& r) {
  nlohmann::json doc;
  doc["objects"] = r.objects();
  doc["found"] = r.found();
  doc["over_segmented"] = r.over();
  doc["under_segmented"] = r.under();
  doc["under_segmented_objects"] = r.under_objects();
  doc["spurious"] = r.spurious();
  doc["segments"] = r.segments();
  nlohmann::json scenes = nlohmann::json::array();
  for (const SegmentationScene& s : r.scenes) {
    scenes.push_back({{"file", s.file},
                      {"objects", s.objects},
                      {"found", s.found},
                      {"over_segmented", s.over},
                      {"under_segmented", s.under},
                      {"under_segmented_objects", s.under_objects},
                      {"spurious", s.spurious},
                      {"segments", s.segments},
                      {"mean_share", s.mean_share},
                      {"pose_found", s.pose_found},
                      {"camera_above_support_m", s.drop_m},
                      {"support_tilt_deg", s.tilt_deg},
                      {"support_is_floor", s.support_is_floor},
                      {"segment_ms", s.ms},
                      {"true_facts", s.true_facts},
                      {"believed_facts", s.believed_facts}});
  }
  doc["scenes"] = scenes;
  auto counts = [](const FactCounts& c) {
    return nlohmann::json{{"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}, {"F", c.F()}};
  };
  doc["facts"] = {
      {"on", counts(r.on())}, {"on_table", counts(r.on_table())}, {"clear", counts(r.clear())}};
  return doc.dump(1) + "\n";
}

}  // namespace scenecheck::harness
