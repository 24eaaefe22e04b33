// Recognition trained from the catalog's meshes with the project's renderer, tried on
// rendered scenes with the Xtion's noise, and the template cache that keeps the training.

#include "scenecheck/perception/recognition.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "project_catalog.h"
#include "scenecheck/harness/eval.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/harness/training.h"
#include "scenecheck/perception/pipeline.h"
#include "scenecheck/perception/segmentation.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;

// A folder of its own for each test process, removed at exit.
class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("scenecheck_tools_recognition_" +
                                                  std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const TempDir& Scratch() {
  static const TempDir dir;
  return dir;
}

// Few types, so that training takes a fraction of a second.
TrainingParams SmallTraining() {
  TrainingParams p;
  p.types = {"blue_pin", "red_pin", "red_block"};
  return p;
}

const perception::Recogniser& Pins() {
  static const TrainedModel model =
      LoadOrTrain(ProjectCatalog(), SmallTraining(), (Scratch().path() / "pins").string());
  return *model.recogniser;
}

// The same model, shared as a pipeline holds it.
std::shared_ptr<const perception::Recogniser> SharedPins() {
  static const std::shared_ptr<const perception::Recogniser> model =
      LoadOrTrain(ProjectCatalog(), SmallTraining(), (Scratch().path() / "pins").string())
          .recogniser;
  return model;
}

struct Shot {
  sim::CapturedFrame capture;
  perception::CameraIntrinsics K{640, 480, 577.3, 577.3, 319.5, 239.5, 0.8, 3.5};
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  perception::RgbdFrame Frame() const { return capture.Frame(K); }
};

// One object on the table, seen by the robot's Xtion (with its noise) in a given light.
// frame_index draws the sensor's noise.
Shot Capture(const std::string& type, const Eigen::Vector3d& xyz, double yaw_deg,
             double light_scale = 1.0, double light_kelvin = 6500.0, int frame_index = 0) {
  std::ostringstream yaml;
  yaml << "name: t\nseed: 11\nsupport: table\ntable: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}\n"
       << "objects:\n  - {id: o, type: " << type << ", xyz: [" << xyz.x() << ", " << xyz.y()
       << ", " << xyz.z() << "], yaw_deg: " << yaw_deg << "}\n";
  const sim::SceneDescription scene = sim::ParseScene(yaml.str(), "test", ProjectCatalog());
  sim::World world(scene, ProjectCatalog());
  world.Settle();
  const sim::SensorModel sensor = sim::SensorPreset("xtion");
  sim::RgbdCamera camera(sensor, sim::MakeOsMesaRenderer());
  camera.light().intensity *= light_scale;
  camera.light().ambient *= light_scale;
  camera.light().colour_rgb = sim::ColourTemperatureRgb(light_kelvin);
  Shot shot;
  shot.K = sensor.K;
  camera.Capture(world, frame_index, &shot.capture);
  shot.centre_W = world.Object("o").p_W_center;
  return shot;
}

// The angle between two colours seen as directions in rgb (deg).
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

std::set<std::string> Types(const std::vector<perception::Detection>& found,
                            perception::Source source) {
  std::set<std::string> out;
  for (const auto& d : found) {
    if (d.source == source && d.type) out.insert(*d.type);
  }
  return out;
}

TEST(ToolsRecognitionTest, SymmetryOfTheCatalogShapesIsFoundFromRenders) {
  const auto renderer = sim::MakeOsMesaRenderer();
  const TrainingParams p;
  constexpr double kPi = 3.14159265358979323846;
  EXPECT_EQ(ShapeSymmetry(ProjectCatalog().Get("red_pin"), p, renderer.get()), 0.0);
  EXPECT_EQ(ShapeSymmetry(ProjectCatalog().Get("beach_ball"), p, renderer.get()), 0.0);
  EXPECT_NEAR(ShapeSymmetry(ProjectCatalog().Get("red_block"), p, renderer.get()), kPi / 2, 1e-9);
  EXPECT_NEAR(ShapeSymmetry(ProjectCatalog().Get("black_box"), p, renderer.get()), kPi, 1e-9);
}

TEST(ToolsRecognitionTest, RenderedRedPinIsFoundWhereItStands) {
  const Shot shot = Capture("red_pin", {1.25, 0.12, 0.72}, 30.0);
  const perception::RgbdFrame frame = shot.Frame();
  const auto found = Pins().Detect(frame);
  bool hs = false;
  for (const auto& d : found) {
    if (d.source != perception::Source::kLinemodHs) continue;
    EXPECT_EQ(d.type.value_or(""), "red_pin");
    EXPECT_EQ(d.colour.value_or(""), "red");
    EXPECT_LT((d.box_W.center_W - shot.centre_W).norm(), 0.02)
        << "found at " << d.box_W.center_W.transpose() << ", truth " << shot.centre_W.transpose();
    hs = true;
  }
  EXPECT_TRUE(hs);
}

TEST(ToolsRecognitionTest, RedPinIsNotReportedBlueAfterTheHistogramCheck) {
  const Shot shot = Capture("red_pin", {1.45, -0.15, 0.72}, 0.0);
  const perception::RgbdFrame frame = shot.Frame();
  perception::MatchParams all = Pins().params();
  all.best_type_only = false;
  const auto found = Pins().Detect(frame, perception::Segment(frame), all);
  // LINE-MOD alone sees a pin of either colour; the histogram keeps the red one.
  EXPECT_EQ(Types(found, perception::Source::kLinemod),
            (std::set<std::string>{"blue_pin", "red_pin"}));
  EXPECT_EQ(Types(found, perception::Source::kLinemodHs), (std::set<std::string>{"red_pin"}));
}

TEST(ToolsRecognitionTest, HistogramOfOneObjectUnderTwoLightLevelsStaysAboveThreshold) {
  const perception::TemplateParams p;
  auto histogram = [&](const Shot& s) {
    cv::Mat mask;
    cv::compare(s.capture.images.instance, 0, mask, cv::CMP_NE);
    return perception::HsHistogram(s.capture.images.bgr, mask, p);
  };
  const cv::Mat bright = histogram(Capture("red_pin", {1.3, 0.0, 0.72}, 0.0, 1.0));
  const cv::Mat dim = histogram(Capture("red_pin", {1.3, 0.0, 0.72}, 0.0, 0.45));
  const cv::Mat blue = histogram(Capture("blue_pin", {1.3, 0.0, 0.72}, 0.0, 1.0));
  const double threshold = perception::MatchParams{}.min_histogram_correlation;
  EXPECT_GT(perception::HistogramCorrelation(bright, dim), threshold);
  EXPECT_LT(perception::HistogramCorrelation(bright, blue), threshold);
}

TEST(ToolsRecognitionTest, CacheIsReusedWhenValidAndRebuiltWhenParamsChangeOrFileIsCorrupt) {
  const std::string dir = (Scratch().path() / "cache").string();
  TrainingParams p;
  p.types = {"red_block"};
  const TrainedModel first = LoadOrTrain(ProjectCatalog(), p, dir);
  EXPECT_FALSE(first.from_cache);
  ASSERT_FALSE(first.path.empty());
  EXPECT_TRUE(fs::exists(first.path));
  const TrainedModel second = LoadOrTrain(ProjectCatalog(), p, dir);
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(second.path, first.path);
  EXPECT_EQ(second.recogniser->num_templates(), first.recogniser->num_templates());

  // A changed parameter is another key, another model.
  TrainingParams q = p;
  q.elevations_deg = {10.0, 30.0};
  EXPECT_NE(CacheKey(ProjectCatalog(), q), CacheKey(ProjectCatalog(), p));
  const TrainedModel other = LoadOrTrain(ProjectCatalog(), q, dir);
  EXPECT_FALSE(other.from_cache);
  EXPECT_EQ(other.recogniser->num_templates(), 2 * 6);  // 2 elevations x 6 azimuths (90 deg)

  // A corrupt file is rebuilt, not crashed on.
  { std::ofstream(first.path, std::ios::trunc) << "garbage"; }
  std::string said;
  const TrainedModel rebuilt =
      LoadOrTrain(ProjectCatalog(), p, dir, false, {}, [&](const std::string& s) { said += s; });
  EXPECT_FALSE(rebuilt.from_cache);
  EXPECT_NE(said.find("unreadable"), std::string::npos) << said;
  EXPECT_TRUE(LoadOrTrain(ProjectCatalog(), p, dir).from_cache);
}

TEST(ToolsRecognitionTest, ChangedMeshContentsChangeTheCacheKey) {
  const fs::path dir = Scratch().path() / "catalog";
  fs::create_directories(dir);
  fs::copy_file(fs::path(SCENECHECK_SOURCE_DIR) / "meshes" / "red_block.ply", dir / "red_block.ply",
                fs::copy_options::overwrite_existing);
  {
    std::ofstream(dir / "catalog.yaml")
        << "types:\n  red_block: {mesh: red_block.ply, colour: red, size: [0.06, 0.06, 0.06], "
           "mass: 0.15}\n";
  }
  TrainingParams p;
  p.types = {"red_block"};
  const std::string before = CacheKey(sim::Catalog::Load((dir / "catalog.yaml").string()), p);
  { std::ofstream(dir / "red_block.ply", std::ios::app) << "\n"; }
  const std::string after = CacheKey(sim::Catalog::Load((dir / "catalog.yaml").string()), p);
  EXPECT_NE(before, after);
  EXPECT_EQ(after, CacheKey(sim::Catalog::Load((dir / "catalog.yaml").string()), p));
}

TEST(ToolsRecognitionTest, TouchingBlocksOfTwoColoursAreTwoTypedObjects) {
  RecognitionConfig config;
  config.cache_dir = (Scratch().path() / "stack").string();
  config.training.types = {"red_block", "blue_block"};
  ConfigureRecognition(config);
  const sim::SceneDescription scene = sim::ParseScene(
      "name: touching\nseed: 4\nsupport: table\ntable: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}\n"
      "objects:\n"
      "  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}\n"
      "  - {id: b, type: blue_block, xyz: [1.2, 0.0605, 0.72]}\n"
      "steps:\n  - observe: 5\n",
      "test", ProjectCatalog());
  const RunResult result = RunScenario(scene, ProjectCatalog());
  ConfigureRecognition(RecognitionConfig{});
  ASSERT_FALSE(result.frames.empty());
  std::map<std::string, std::string> types;
  for (const ObjectRecord& o : result.frames.back().objects) types[o.id] = o.type.value_or("");
  EXPECT_EQ(types["a"], "red_block");
  EXPECT_EQ(types["b"], "blue_block");
  EXPECT_EQ(types.size(), 2u);
}

TEST(ToolsRecognitionTest, PipelineNamesTheSegmentAndMatchOfEveryDetectionAndWhyOthersFailed) {
  // A red pin: LINE-MOD matches the red and the blue pin's templates alike; the H-S
  // histogram verifies the red one and turns the blue one down, with the reason.
  const Shot shot = Capture("red_pin", {1.45, -0.15, 0.72}, 0.0);
  perception::PipelineParams params;
  params.match = SharedPins()->params();
  params.match.best_type_only = false;
  perception::Pipeline pipeline(params, SharedPins());
  const perception::PipelineResult r = pipeline.Run(shot.Frame());
  ASSERT_FALSE(r.segments.empty());
  ASSERT_FALSE(r.planes.empty());
  for (std::size_t i = 0; i < r.segments.size(); ++i) EXPECT_EQ(r.segments[i].from.segment, i);

  int lm_red = -1, hs_red = -1;
  for (const perception::Detection& d : r.recognised) {
    ASSERT_GE(d.from.segment, 0);
    ASSERT_LT(d.from.segment, static_cast<int>(r.segments.size()));
    EXPECT_GT((d.roi & r.segments[d.from.segment].roi).area(), 0);
    EXPECT_GE(d.from.match, 0);
    if (d.type != "red_pin") continue;
    if (d.source == perception::Source::kLinemod) lm_red = d.from.match;
    if (d.source == perception::Source::kLinemodHs) hs_red = d.from.match;
  }
  EXPECT_GE(hs_red, 0);
  EXPECT_EQ(lm_red, hs_red);

  bool blue_refused = false;
  for (const perception::Rejection& x : r.rejections) {
    EXPECT_FALSE(x.stage.empty());
    EXPECT_FALSE(x.reason.empty());
    if (x.stage == "verify" && x.type == "blue_pin") {
      blue_refused = true;
      EXPECT_EQ(x.reason, "H-S histogram does not correlate");
      EXPECT_LT(x.score, params.match.min_histogram_correlation);
    }
  }
  EXPECT_TRUE(blue_refused);
  // What the KB receives: the segments (none split here) and then every recognition.
  EXPECT_EQ(r.detections.size(), r.segments.size() + r.recognised.size());
}

TEST(ToolsRecognitionTest, ABluePinUnderAWarmLightIsVerifiedBlueOnceTheFrameIsWhiteBalanced) {
  // Under a 3000 K bulb the camera sees the blue channel at 0.39 of daylight's and the
  // red at 1.42: the pin's hue leaves its model's histogram. The table, grey, shows the
  // light's colour; divided out, the pin is blue again.
  const Shot warm = Capture("blue_pin", {1.45, -0.15, 0.72}, 0.0, 1.0, 3000.0);
  perception::PipelineParams params;
  params.match = SharedPins()->params();
  params.match.best_type_only = false;
  params.white.enabled = false;
  perception::Pipeline raw(params, SharedPins());
  const perception::PipelineResult as_seen = raw.Run(warm.Frame());
  // LINE-MOD reads the shape either way; the histogram turns the pin down as seen.
  EXPECT_EQ(Types(as_seen.recognised, perception::Source::kLinemod).count("blue_pin"), 1u)
      << ::testing::PrintToString(Types(as_seen.recognised, perception::Source::kLinemod));
  EXPECT_EQ(Types(as_seen.recognised, perception::Source::kLinemodHs).count("blue_pin"), 0u);
  EXPECT_EQ(as_seen.light_rgb, Eigen::Vector3d::Ones());

  params.white.enabled = true;
  perception::Pipeline balanced(params, SharedPins());
  const perception::PipelineResult r = balanced.Run(warm.Frame());
  EXPECT_EQ(Types(r.recognised, perception::Source::kLinemodHs),
            (std::set<std::string>{"blue_pin"}));
  const Eigen::Vector3d truth = sim::ColourTemperatureRgb(3000.0);
  EXPECT_LT(AngleDeg(r.light_rgb, truth), params.white.uncertainty_deg + 2.0);

  // In daylight the frame is balanced by less than a degree.
  const Shot day = Capture("blue_pin", {1.45, -0.15, 0.72}, 0.0);
  EXPECT_LT(AngleDeg(balanced.Run(day.Frame()).light_rgb, Eigen::Vector3d::Ones()), 1.0);
}

TEST(ToolsRecognitionTest, PipelineWithoutARecogniserPassesTheSegmentsOn) {
  const Shot shot = Capture("red_pin", {1.45, -0.15, 0.72}, 0.0);
  perception::Pipeline pipeline;
  const perception::PipelineResult r = pipeline.Run(shot.Frame());
  ASSERT_EQ(r.segments.size(), 1u);
  EXPECT_TRUE(r.recognised.empty());
  EXPECT_TRUE(r.rejections.empty());
  ASSERT_EQ(r.detections.size(), 1u);
  EXPECT_EQ(r.detections[0].source, perception::Source::kSegmentation);
  EXPECT_EQ(r.detections[0].from.segment, 0);
  EXPECT_LT((r.detections[0].box_W.center_W - shot.centre_W).norm(), 0.03);
}

TEST(ToolsRecognitionTest, PipelineRefusesInvalidStageParameters) {
  perception::PipelineParams params;
  params.split.slab_fraction = 1.0;
  EXPECT_THROW(perception::Pipeline{params}, std::invalid_argument);
  params = {};
  params.stacked.max_copies = 1;
  EXPECT_THROW(perception::Pipeline{params}, std::invalid_argument);
  params = {};
  params.reuse.max_scale_error = 1.0;
  EXPECT_THROW(perception::Pipeline{params}, std::invalid_argument);
  params = {};
  params.reuse.colour_tolerance = -1;
  EXPECT_THROW(perception::Pipeline{params}, std::invalid_argument);
}

// The verified detection of a type among what the pipeline recognised; null when none.
const perception::Detection* FindVerified(const perception::PipelineResult& r,
                                          const std::string& type) {
  for (const perception::Detection& d : r.recognised) {
    if (d.source == perception::Source::kLinemodHs && d.type == type) return &d;
  }
  return nullptr;
}

// Its box; none when it is not there.
std::optional<perception::OrientedBox> Verified(const perception::PipelineResult& r,
                                                const std::string& type) {
  const perception::Detection* d = FindVerified(r, type);
  return d ? std::optional<perception::OrientedBox>(d->box_W) : std::nullopt;
}

TEST(ToolsRecognitionTest, LineModSearchesAgainOnlyWhereTheFrameChanged) {
  perception::PipelineParams params;
  params.match = SharedPins()->params();
  params.reuse.enabled = true;
  perception::Pipeline pipeline(params, SharedPins());
  const Eigen::Vector3d at(1.45, -0.15, 0.72);
  const Shot first = Capture("red_pin", at, 0.0);
  const perception::PipelineResult r0 = pipeline.Run(first.Frame());
  EXPECT_GE(r0.regions_searched, 1);
  EXPECT_EQ(r0.regions_recalled, 0);
  const auto pin0 = Verified(r0, "red_pin");
  ASSERT_TRUE(pin0);

  // The same scene, the sensor's noise drawn anew: the matches are recalled, and the pin
  // is localised and verified on the new frame's points as before.
  const Shot again = Capture("red_pin", at, 0.0, 1.0, 6500.0, 7);
  const perception::PipelineResult r1 = pipeline.Run(again.Frame());
  EXPECT_EQ(r1.regions_searched, 0);
  EXPECT_GE(r1.regions_recalled, 1);
  const auto pin1 = Verified(r1, "red_pin");
  ASSERT_TRUE(pin1);
  EXPECT_LT((pin1->center_W - again.centre_W).norm(), 0.02);
  EXPECT_LT((pin1->center_W - pin0->center_W).norm(), 0.01);

  // The same shape in another colour, where the red pin stood: only its colour tells, and
  // the region is searched again.
  const Shot blue = Capture("blue_pin", at, 0.0, 1.0, 6500.0, 8);
  const perception::PipelineResult r2 = pipeline.Run(blue.Frame());
  EXPECT_GE(r2.regions_searched, 1);
  EXPECT_TRUE(Verified(r2, "blue_pin"));
  EXPECT_FALSE(Verified(r2, "red_pin"));

  // The blue pin moved by 1.5 cm: searched again, found where it stands now.
  const Shot moved =
      Capture("blue_pin", at + Eigen::Vector3d(0.0, 0.015, 0.0), 0.0, 1.0, 6500.0, 9);
  const perception::PipelineResult r3 = pipeline.Run(moved.Frame());
  EXPECT_GE(r3.regions_searched, 1);
  const auto pin3 = Verified(r3, "blue_pin");
  ASSERT_TRUE(pin3);
  EXPECT_LT((pin3->center_W - moved.centre_W).norm(), 0.02);

  // Without the memory, every frame is searched.
  params.reuse.enabled = false;
  perception::Pipeline searching(params, SharedPins());
  searching.Run(first.Frame());
  const perception::PipelineResult r4 = searching.Run(again.Frame());
  EXPECT_GE(r4.regions_searched, 1);
  EXPECT_EQ(r4.regions_recalled, 0);
}

// Its LINE-MOD similarity; none when it is not there.
std::optional<double> VerifiedSimilarity(const perception::PipelineResult& r,
                                         const std::string& type) {
  const perception::Detection* d = FindVerified(r, type);
  return d ? std::optional<double>(d->similarity) : std::nullopt;
}

TEST(ToolsRecognitionTest, RecalledMatchesAreScoredOnTheFrameTheyAreUsedIn) {
  const Eigen::Vector3d at(1.45, -0.15, 0.72);
  const Shot first = Capture("red_pin", at, 0.0);
  const Shot again = Capture("red_pin", at, 0.0, 1.0, 6500.0, 7);
  perception::PipelineParams params;
  params.match = SharedPins()->params();
  // A search of the second frame alone: its own ranking and scores.
  perception::Pipeline searching(params, SharedPins());
  const auto searched = VerifiedSimilarity(searching.Run(again.Frame()), "red_pin");
  ASSERT_TRUE(searched);
  auto recalled = [&](bool rescore, double* first_similarity) {
    perception::PipelineParams p = params;
    p.reuse.enabled = true;
    p.reuse.rescore = rescore;
    perception::Pipeline pipeline(p, SharedPins());
    *first_similarity = VerifiedSimilarity(pipeline.Run(first.Frame()), "red_pin").value_or(-1.0);
    const perception::PipelineResult r = pipeline.Run(again.Frame());
    EXPECT_GE(r.regions_recalled, 1);
    EXPECT_EQ(r.regions_searched, 0);
    return VerifiedSimilarity(r, "red_pin");
  };
  double s0 = 0.0, s0_again = 0.0;
  const auto kept = recalled(false, &s0);
  ASSERT_TRUE(kept);
  const auto rescored = recalled(true, &s0_again);
  ASSERT_TRUE(rescored);
  EXPECT_DOUBLE_EQ(s0_again, s0) << "the first frame is searched alike in both";
  // Not scored again, the second frame's pin has the first frame's score; scored again,
  // the score a search of the second frame gives it.
  EXPECT_DOUBLE_EQ(*kept, s0);
  EXPECT_NEAR(*rescored, *searched, 1e-6);
  EXPECT_NE(*searched, s0) << "the two frames' noise should tell";
}

// A scene settled, and the robot's Xtion (with its noise) to capture it in the scene's light.
struct Staged {
  explicit Staged(const sim::SceneDescription& scene)
      : world(scene, ProjectCatalog()),
        sensor(sim::SensorPreset("xtion")),
        camera(sensor, sim::MakeOsMesaRenderer()) {
    world.Settle();
    camera.SetLight(scene.light);
  }
  sim::World world;
  sim::SensorModel sensor;
  sim::RgbdCamera camera;
};

// Recognition trained on the given types only, cached in the scratch folder `name`.
std::shared_ptr<const perception::Recogniser> TrainedOn(std::vector<std::string> types,
                                                        const std::string& name) {
  TrainingParams training;
  training.types = std::move(types);
  return LoadOrTrain(ProjectCatalog(), training, (Scratch().path() / name).string()).recogniser;
}

TEST(ToolsRecognitionTest, AMatchWhoseModelTheCameraSeesThroughIsDropped) {
  // The scene grammar's pyramid 115 (broad mix, seed 1) in its warm light: three red
  // blocks in a pyramid, one segment, on which LINE-MOD matches the black box's 20 cm
  // template (H-S turns it down, and the type stuck). Drawn where it would stand, that box
  // shows the table past its edges in 12-16 % of its cells; the true black box beside it,
  // none. The match is dropped; with the check off it is there.
  const sim::SceneDescription scene = sim::ParseScene(
      "name: pyramid\nseed: 13496456266599117605\nsupport: table\n"
      "table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: wood, colour: [205, 165, 120]}\n"
      "floor: {surface: tiles, colour: [200, 195, 185]}\n"
      "robot:\n  camera: xtion\n  mount: {xyz: [0, 0, 1.3227], pitch_deg: 31.218}\n"
      "  base: {xy: [-0.3074, -0.0434], yaw_deg: 0}\n"
      "light: {intensity: 0.5197, ambient: 0.2274, temperature_k: 4150, direction: [0.4747, "
      "0.2493, 0.8441]}\n"
      "objects:\n"
      "  - {id: o1, type: red_block, xyz: [1.0615, -0.1075, 0.72], yaw_deg: -84.79}\n"
      "  - {id: o2, type: red_block, xyz: [1.0674, -0.1721, 0.72], yaw_deg: -84.79}\n"
      "  - {id: o3, type: red_block, xyz: [1.0645, -0.1398, 0.78], yaw_deg: -84.79}\n"
      "  - {id: o4, type: black_box, xyz: [1.2008, 0.1264, 0.72], yaw_deg: 92.13}\n",
      "test", ProjectCatalog());
  Staged staged(scene);
  sim::World& world = staged.world;
  const sim::SensorModel& sensor = staged.sensor;
  sim::RgbdCamera& camera = staged.camera;
  const std::shared_ptr<const perception::Recogniser> recogniser =
      TrainedOn({"red_block", "black_box"}, "boxes");
  const Eigen::Vector3d pyramid = world.Object("o3").p_W_center;
  const Eigen::Vector3d box = world.Object("o4").p_W_center;
  auto near = [](const perception::Detection& d, const Eigen::Vector3d& p) {
    return (d.box_W.center_W.head<2>() - p.head<2>()).norm() < 0.1;
  };
  int on_pyramid = 0, on_pyramid_unchecked = 0, on_box = 0;
  for (int frame = 0; frame < 5; ++frame) {
    sim::CapturedFrame capture;
    camera.Capture(world, frame, &capture);
    for (const bool check : {true, false}) {
      perception::PipelineParams params;
      params.match = recogniser->params();
      if (!check) params.match.max_see_through_fraction = 1.0;
      perception::Pipeline pipeline(params, recogniser);
      for (const perception::Detection& d : pipeline.Run(capture.Frame(sensor.K)).recognised) {
        if (d.source != perception::Source::kLinemod || d.type != "black_box") continue;
        if (near(d, pyramid)) ++(check ? on_pyramid : on_pyramid_unchecked);
        if (check && near(d, box)) ++on_box;
      }
    }
  }
  EXPECT_EQ(on_pyramid, 0);
  EXPECT_GT(on_pyramid_unchecked, 0) << "the scene no longer shows the false match";
  EXPECT_EQ(on_box, 5);
}

// A stack of unknown boxes topped by `top` (a scene line), seen by the default camera.
sim::SceneDescription StackTopped(const std::string& top) {
  return sim::ParseScene(
      "name: stack\nseed: 3\nsupport: table\ntable: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0, 0]}\n"
      "objects:\n"
      "  - {id: base, type: unknown_box, size: [0.20, 0.20, 0.06], colour: [220, 190, 60], "
      "xyz: [1.05, 0.0, 0.72], yaw_deg: 20}\n"
      "  - {id: mid, type: unknown_box, size: [0.12, 0.13, 0.05], colour: [235, 235, 230], "
      "on: base}\n"
      "  - " +
          top + "\n",
      "test", ProjectCatalog());
}

TEST(ToolsRecognitionTest, AModelTallerThanTheRoomOverItsSegmentsFootIsDropped) {
  // A flat dark box (20 x 15 x 5 cm) on a smaller white box whose top it hides: LINE-MOD
  // matches the black box's template (20 x 15 x 10 cm) on it, and set down on the wide
  // box under both, that model had room above the table. Segmentation saw the flat box
  // stand on the white one: between that foot and its highest point there are 5 cm, not
  // 10, and the match is dropped. The black box itself on the same stack is found.
  const std::shared_ptr<const perception::Recogniser> recogniser =
      TrainedOn({"black_box", "yellow_block"}, "stack");
  auto black_boxes = [&](const sim::SceneDescription& scene) {
    Staged staged(scene);
    perception::PipelineParams params;
    params.match = recogniser->params();
    perception::Pipeline pipeline(params, recogniser);
    const Eigen::Vector3d top = staged.world.Object("top").p_W_center;
    int found = 0;
    for (int frame = 0; frame < 5; ++frame) {
      sim::CapturedFrame capture;
      staged.camera.Capture(staged.world, frame, &capture);
      for (const perception::Detection& d :
           pipeline.Run(capture.Frame(staged.sensor.K)).recognised) {
        found += d.source == perception::Source::kLinemod && d.type == "black_box" &&
                 (d.box_W.center_W.head<2>() - top.head<2>()).norm() < 0.1;
      }
    }
    return found;
  };
  EXPECT_EQ(black_boxes(StackTopped("{id: top, type: unknown_box, size: [0.20, 0.15, 0.05], "
                                    "colour: [30, 30, 30], on: mid}")),
            0);
  EXPECT_EQ(black_boxes(StackTopped("{id: top, type: black_box, on: mid}")), 5);
}

TEST(ToolsRecognitionTest, TheLowerBlocksOfAPyramidAreAskedForRoomOverTheTable) {
  // The scene grammar's pyramid 289 (broad mix, seed 7), seen from a camera 13 cm above
  // the blocks' tops: a green block across a red and a blue one. The room check looks up
  // the segment its match stands on by the middle of the matched surface; by the image
  // rectangle the template overlaps most it was the green block's, which stands on the
  // other two, and their own true matches had no room under its foot.
  const sim::SceneDescription scene = sim::ParseScene(
      "name: pyramid\nseed: 7583182350110078097\nsupport: table\n"
      "table: {size: [1, 0.8, 0.72], xyz: [1.3, 0, 0], surface: laminate, colour: [200, 185, "
      "160]}\n"
      "floor: {surface: tiles, colour: [150, 150, 150]}\n"
      "robot:\n  camera: xtion\n  mount: {xyz: [0, 0, 0.8495], pitch_deg: 10.7528}\n"
      "  base: {xy: [0.0486, 0.1319], yaw_deg: 0}\n"
      "light: {intensity: 0.6786, ambient: 0.2969, temperature_k: 3601, direction: [-0.4615, "
      "-0.4209, 0.7809]}\n"
      "objects:\n"
      "  - {id: o1, type: red_block, xyz: [1.3018, 0.1680, 0.72], yaw_deg: -76.64}\n"
      "  - {id: o2, type: blue_block, xyz: [1.3190, 0.0959, 0.72], yaw_deg: -76.64}\n"
      "  - {id: o3, type: green_block, xyz: [1.3104, 0.1319, 0.78], yaw_deg: -76.64}\n",
      "test", ProjectCatalog());
  Staged staged(scene);
  const std::shared_ptr<const perception::Recogniser> recogniser =
      TrainedOn({"red_block", "blue_block", "green_block"}, "rgb_blocks");
  perception::PipelineParams params;
  params.match = recogniser->params();
  perception::Pipeline pipeline(params, recogniser);
  std::map<std::string, int> found;
  int segmented = 0;  // frames in which segmentation found the pyramid
  for (int frame = 0; frame < 5; ++frame) {
    sim::CapturedFrame capture;
    staged.camera.Capture(staged.world, frame, &capture);
    const perception::PipelineResult r = pipeline.Run(capture.Frame(staged.sensor.K));
    segmented += !r.segments.empty();
    for (const perception::Detection& d : r.recognised) {
      if (d.source != perception::Source::kLinemod) continue;
      for (const char* id : {"o1", "o2", "o3"}) {
        const Eigen::Vector3d p = staged.world.Object(id).p_W_center;
        found[id] += (d.box_W.center_W - p).norm() < 0.03;
      }
    }
  }
  // Under this 3601 K light, white balanced, one frame of the five has no segment at all
  // (the camera sees the blocks' tops at a grazing angle); in every other all three match.
  EXPECT_GE(segmented, 4);
  EXPECT_EQ(found["o1"], segmented);
  EXPECT_EQ(found["o2"], segmented);
  EXPECT_EQ(found["o3"], segmented);
}

TEST(ToolsRecognitionTest, APinTallAsStackedBlocksOfItsColourStaysOnePin) {
  // Seed 1's trial 1: a blue pin on the floor 2 m away, 24 cm of it seen, as tall as
  // four blue blocks and of their colour. Split as stacked copies, no copy is a block;
  // whole, it is the pin. The pipeline keeps it whole.
  RecognitionEvalOptions options;
  options.types = {"blue_pin"};
  options.trials = 2;
  options.seed = 1;
  const RecognitionReport report = EvalRecognition(ProjectCatalog(), options);
  ASSERT_EQ(report.trials.size(), 2u);
  const RecognitionTrial& t = report.trials[1];
  EXPECT_TRUE(t.on_ground);
  EXPECT_EQ(t.linemod_hs, std::vector<std::string>{"blue_pin"});
  EXPECT_GE(t.location_error_m, 0.0);
  EXPECT_LT(t.location_error_m, 0.03);
}

}  // namespace
}  // namespace scenecheck::harness
