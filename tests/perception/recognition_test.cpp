// Recognition without the simulator: templates from analytic ray-cast views of cubes and
// a sphere, matched in ray-cast scenes whose geometry is the ground truth.

#include "scenecheck/perception/recognition.h"

#include <gtest/gtest.h>
#include <malloc.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <stdexcept>

#include "test_scene.h"

namespace scenecheck::perception {
namespace {

namespace rc = raycast;
constexpr double kDeg = M_PI / 180.0;

// A template view of one shape alone, camera on -x at `elevation_deg` looking at the
// shape's centre from the canonical depth, the shape turned by yaw_deg.
TemplateView View(const std::string& type, const std::string& colour, const rc::TestScene& shape,
                  const Eigen::Vector3d& size_m, double elevation_deg, double yaw_deg,
                  double symmetry_rad) {
  const CameraIntrinsics K(160, 160, 577.3, 577.3, 79.5, 79.5, 0.05, 10.0);
  const Eigen::Vector3d centre(0.0, 0.0, 0.5 * size_m.z());
  const double e = elevation_deg * kDeg, d = 1.2;
  const Eigen::Isometry3d X_WC =
      rc::CameraPose(centre + d * Eigen::Vector3d(-std::cos(e), 0.0, std::sin(e)), e);
  const RgbdFrame f = rc::Render(shape, K, X_WC);
  TemplateView v;
  v.type = type;
  v.colour = colour;
  v.size_m = size_m;
  v.K = K;
  v.bgr = f.rgb().clone();
  v.depth = f.depth().clone();
  cv::compare(f.depth(), 0.0, v.mask, cv::CMP_GT);
  v.X_CO = X_WC.inverse() *
           Eigen::Isometry3d(Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()));
  v.shape_symmetry_rad = symmetry_rad;
  return v;
}

std::vector<TemplateView> CubeViews(const std::string& type, const std::string& colour,
                                    const rc::Rgb& rgb) {
  std::vector<TemplateView> views;
  for (double elevation : {8.0, 16.0, 24.0, 32.0}) {
    for (double azimuth = 0.0; azimuth < 90.0; azimuth += 15.0) {
      rc::TestScene shape;
      shape.floor = false;
      shape.boxes.push_back(rc::Cube(0.0, 0.0, 0.0, rgb, -azimuth * kDeg));
      views.push_back(View(type, colour, shape, Eigen::Vector3d::Constant(0.06), elevation,
                           -azimuth, M_PI / 2.0));
    }
  }
  return views;
}

std::vector<TemplateView> BallViews() {
  std::vector<TemplateView> views;
  for (double elevation : {8.0, 16.0, 24.0, 32.0}) {
    rc::TestScene shape;
    shape.floor = false;
    rc::SphereShape ball;
    ball.center_W = Eigen::Vector3d(0.0, 0.0, 0.05);
    ball.radius_m = 0.05;
    ball.colours = {{240, 120, 170}};
    shape.spheres.push_back(ball);
    views.push_back(
        View("pink_ball", "pink", shape, Eigen::Vector3d::Constant(0.1), elevation, 0.0, 0.0));
  }
  return views;
}

class RecogniserTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<TemplateView> views = CubeViews("red_cube", "red", rc::kRed);
    for (auto& v : CubeViews("blue_cube", "blue", rc::kBlue)) views.push_back(std::move(v));
    for (auto& v : BallViews()) views.push_back(std::move(v));
    recogniser_ = std::make_unique<Recogniser>(Recogniser::Train(views, TemplateParams{}, "test"));
  }
  static void TearDownTestSuite() { recogniser_.reset(); }

  // A scene on the floor seen by the robot's camera, with the sensor's depth noise.
  static RgbdFrame Scene(const rc::TestScene& scene) {
    rc::RenderOptions noise;
    noise.depth_sigma_per_m2 = 1.425e-3;
    noise.seed = 3;
    return rc::Render(scene, rc::XtionIntrinsics(), rc::RobotCameraPose(), noise);
  }

  static std::set<std::string> Types(const std::vector<Detection>& found, Source source) {
    std::set<std::string> out;
    for (const Detection& d : found) {
      if (d.source == source && d.type) out.insert(*d.type);
    }
    return out;
  }

  static std::unique_ptr<Recogniser> recogniser_;
};

std::unique_ptr<Recogniser> RecogniserTest::recogniser_;

// LINE-MOD allocates its response maps afresh for every region: with glibc's defaults a
// block of that size is mapped and unmapped each time. Once the process retains freed
// memory, a 24 MB block freed stays in the heap for the next frame.
TEST(RetainFreedMemoryTest, AFreedLargeBlockStaysInTheHeap) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the address sanitizer's allocator replaces glibc's";
#endif
  scenecheck::perception::RetainFreedMemory();
  const std::size_t free_before = mallinfo2().fordblks;
  constexpr std::size_t kBlock = 24u << 20;
  char* block = static_cast<char*>(std::malloc(kBlock));
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBlock);
  std::free(block);
  EXPECT_GE(mallinfo2().fordblks, free_before + kBlock);
}

TEST(HsHistogramTest, GreyPixelsShareOneBinWhateverTheirValue) {
  cv::Mat bgr(4, 4, CV_8UC3, cv::Scalar(40, 40, 40));
  bgr(cv::Rect(0, 0, 4, 2)).setTo(cv::Scalar(200, 203, 198));  // near-white: chroma 5
  const TemplateParams p;
  const cv::Mat h = HsHistogram(bgr, cv::Mat(4, 4, CV_8UC1, cv::Scalar(255)), p);
  // All 16 pixels are achromatic: bin (0, 0), spread a quarter to each neighbour along
  // hue (circularly) and saturation (the edge replicated, so the mass stays).
  EXPECT_FLOAT_EQ(h.at<float>(0, 0), 16.0f * 0.5f * 0.75f);
  EXPECT_FLOAT_EQ(h.at<float>(1, 0), 16.0f * 0.25f * 0.75f);
  EXPECT_FLOAT_EQ(h.at<float>(p.hue_bins - 1, 0), 16.0f * 0.25f * 0.75f);
  EXPECT_FLOAT_EQ(h.at<float>(0, 1), 16.0f * 0.5f * 0.25f);
  EXPECT_FLOAT_EQ(static_cast<float>(cv::sum(h)[0]), 16.0f);
}

TEST(HsHistogramTest, ValueDoesNotMatterButHueDoes) {
  const TemplateParams p;
  const cv::Mat mask(8, 8, CV_8UC1, cv::Scalar(255));
  const cv::Mat red(8, 8, CV_8UC3, cv::Scalar(30, 30, 200));
  const cv::Mat dim_red(8, 8, CV_8UC3, cv::Scalar(15, 15, 100));  // half the light
  const cv::Mat blue(8, 8, CV_8UC3, cv::Scalar(200, 70, 30));
  const cv::Mat pink(8, 8, CV_8UC3, cv::Scalar(170, 120, 240));
  const cv::Mat purple(8, 8, CV_8UC3, cv::Scalar(170, 50, 130));
  EXPECT_GT(HistogramCorrelation(HsHistogram(red, mask, p), HsHistogram(dim_red, mask, p)), 0.9);
  EXPECT_LT(HistogramCorrelation(HsHistogram(red, mask, p), HsHistogram(blue, mask, p)), 0.1);
  EXPECT_LT(HistogramCorrelation(HsHistogram(pink, mask, p), HsHistogram(purple, mask, p)), 0.4);
}

TEST(HsHistogramTest, RedOnBothEndsOfTheHueAxisCorrelates) {
  const TemplateParams p;
  const cv::Mat mask(8, 8, CV_8UC1, cv::Scalar(255));
  const cv::Mat red_lo(8, 8, CV_8UC3, cv::Scalar(20, 30, 200));  // hue just above 0
  const cv::Mat red_hi(8, 8, CV_8UC3, cv::Scalar(30, 20, 200));  // hue just below 180
  EXPECT_GT(HistogramCorrelation(HsHistogram(red_lo, mask, p), HsHistogram(red_hi, mask, p)), 0.4);
}

TEST_F(RecogniserTest, CountsTemplatesPerType) {
  EXPECT_EQ(recogniser_->num_templates("red_cube"), 24);
  EXPECT_EQ(recogniser_->num_templates("blue_cube"), 24);
  EXPECT_EQ(recogniser_->num_templates("pink_ball"), 4);
  EXPECT_EQ(recogniser_->num_templates(), 52);
  EXPECT_EQ(recogniser_->skipped(), 0);
}

TEST_F(RecogniserTest, FindsACubeAtItsPoseWithinTwoCentimetres) {
  rc::TestScene scene;
  scene.boxes.push_back(rc::Cube(1.6, 0.1, 0.0, rc::kRed, 20.0 * kDeg));
  const std::vector<Detection> found = recogniser_->Detect(Scene(scene));
  const Eigen::Vector3d truth(1.6, 0.1, 0.03);
  bool hs = false;
  for (const Detection& d : found) {
    if (d.source != Source::kLinemodHs) continue;
    ASSERT_TRUE(d.type.has_value());
    EXPECT_EQ(*d.type, "red_cube");
    EXPECT_EQ(d.colour.value_or(""), "red");
    EXPECT_GE(d.similarity, 0.8);
    EXPECT_LE(d.similarity, 1.0);
    EXPECT_LT((d.box_W.center_W - truth).norm(), 0.02);
    EXPECT_NEAR(d.box_W.size_m.x(), 0.06, 1e-9);
    // A cube's yaw is known up to a quarter turn.
    const double dyaw = std::remainder(d.box_W.yaw_rad - 20.0 * kDeg, M_PI / 2.0);
    EXPECT_LT(std::abs(dyaw), 5.0 * kDeg);
    hs = true;
  }
  EXPECT_TRUE(hs) << "no LINE-MOD&HS detection";
}

TEST_F(RecogniserTest, LinemodAloneConfusesColoursTheHistogramDoesNot) {
  rc::TestScene scene;
  scene.boxes.push_back(rc::Cube(1.4, -0.15, 0.0, rc::kRed, 5.0 * kDeg));
  MatchParams all_types = recogniser_->params();
  all_types.best_type_only = false;
  const RgbdFrame frame = Scene(scene);
  const std::vector<Detection> found = recogniser_->Detect(frame, Segment(frame), all_types);
  // One shape, two colours: LINE-MOD cannot tell them apart; the histogram can.
  EXPECT_EQ(Types(found, Source::kLinemod), (std::set<std::string>{"blue_cube", "red_cube"}));
  EXPECT_EQ(Types(found, Source::kLinemodHs), (std::set<std::string>{"red_cube"}));
}

TEST_F(RecogniserTest, BestTypeOnlyGivesOneDetectionPerSourceAndObject) {
  rc::TestScene scene;
  scene.boxes.push_back(rc::Cube(1.4, -0.15, 0.0, rc::kBlue, 5.0 * kDeg));
  scene.spheres.push_back({Eigen::Vector3d(1.5, 0.25, 0.05), 0.05, {{240, 120, 170}}});
  const std::vector<Detection> found = recogniser_->Detect(Scene(scene));
  int lm = 0, hs = 0;
  for (const Detection& d : found) {
    lm += d.source == Source::kLinemod;
    hs += d.source == Source::kLinemodHs;
  }
  EXPECT_EQ(lm, 2);
  EXPECT_EQ(hs, 2);
  EXPECT_EQ(Types(found, Source::kLinemodHs), (std::set<std::string>{"blue_cube", "pink_ball"}));
  // Of two equally similar shapes LINE-MOD reports the one whose colours agree.
  EXPECT_EQ(Types(found, Source::kLinemod), (std::set<std::string>{"blue_cube", "pink_ball"}));
}

TEST_F(RecogniserTest, AnEmptyFloorGivesNothing) {
  EXPECT_TRUE(recogniser_->Detect(Scene(rc::TestScene{})).empty());
}

TEST_F(RecogniserTest, SavedAndLoadedModelFindsTheSame) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "scenecheck_recognition_test.yml.gz").string();
  recogniser_->Save(path);
  const Recogniser loaded = Recogniser::Load(path);
  EXPECT_EQ(loaded.tag(), "test");
  EXPECT_EQ(loaded.num_templates(), recogniser_->num_templates());
  EXPECT_EQ(loaded.template_params().Describe(), recogniser_->template_params().Describe());
  rc::TestScene scene;
  scene.boxes.push_back(rc::Cube(1.6, 0.1, 0.0, rc::kRed, 20.0 * kDeg));
  const RgbdFrame frame = Scene(scene);
  const auto a = recogniser_->Detect(frame);
  const auto b = loaded.Detect(frame);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].type, b[i].type);
    EXPECT_EQ(a[i].source, b[i].source);
    EXPECT_DOUBLE_EQ(a[i].similarity, b[i].similarity);
    EXPECT_LT((a[i].box_W.center_W - b[i].box_W.center_W).norm(), 1e-9);
  }
  std::filesystem::remove(path);
}

TEST_F(RecogniserTest, CorruptOrMissingFileThrowsNamingIt) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "scenecheck_recognition_corrupt.yml").string();
  {
    std::ofstream out(path);
    out << "%YAML:1.0\nformat: \"scenecheck-linemod-hs-7\"\ntemplate_params: [1, 2\n";
  }
  try {
    Recogniser::Load(path);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    out << "%YAML:1.0\nformat: \"another-format\"\n";
  }
  EXPECT_THROW(Recogniser::Load(path), std::runtime_error);
  std::filesystem::remove(path);
  EXPECT_THROW(Recogniser::Load(path), std::runtime_error);
}

TEST(RecognitionParamsTest, BadParametersThrow) {
  MatchParams m;
  m.min_similarity = 1.5;
  EXPECT_THROW(m.Validate(), std::invalid_argument);
  m = MatchParams{};
  m.min_histogram_correlation = 2.0;
  EXPECT_THROW(m.Validate(), std::invalid_argument);
  TemplateParams t;
  t.gradient_features = 64;  // LINE-MOD sums 8-bit responses: at most 63 features
  EXPECT_THROW(t.Validate(), std::invalid_argument);
  t = TemplateParams{};
  t.pyramid_T_px.clear();
  EXPECT_THROW(t.Validate(), std::invalid_argument);
  EXPECT_THROW(Recogniser::Train({}, TemplateParams{}), std::invalid_argument);
  TemplateView empty;
  empty.type = "x";
  EXPECT_THROW(Recogniser::Train({empty}, TemplateParams{}), std::invalid_argument);
}

// A segment with the given box whose ROI is the whole image.
Detection WholeImageSegment(const Eigen::Vector3d& center_W, const Eigen::Vector3d& size_m) {
  Detection d;
  d.box_W.center_W = center_W;
  d.box_W.size_m = size_m;
  d.roi = cv::Rect(0, 0, 640, 480);
  return d;
}

// A 6 cm cube recognised by LINE-MOD&HS, centred at center_W.
Detection RecognisedCube(const Eigen::Vector3d& center_W) {
  Detection d;
  d.source = Source::kLinemodHs;
  d.type = "red_cube";
  d.box_W.center_W = center_W;
  d.box_W.size_m = Eigen::Vector3d::Constant(0.06);
  return d;
}

TEST(SplitSegmentsTest, ARecognisedObjectIsCarvedOutOfAMergedSegment) {
  rc::TestScene scene;
  scene.boxes.push_back(rc::Cube(1.5, 0.0, 0.0, rc::kRed));
  scene.boxes.push_back(rc::Cube(1.5, 0.06, 0.0, rc::kRed));  // touching, same colour
  const RgbdFrame frame = rc::Render(scene, rc::XtionIntrinsics(), rc::RobotCameraPose());
  // One segment over both cubes, as Euclidean clustering gives it.
  const Detection merged = WholeImageSegment({1.5, 0.03, 0.03}, {0.06, 0.12, 0.06});
  const Detection cube = RecognisedCube({1.5, 0.0, 0.03});
  const std::vector<Detection> out = SplitSegmentsByRecognition(frame, {merged}, {cube});
  ASSERT_EQ(out.size(), 1u);
  const OrientedBox& rest = out[0].box_W;
  EXPECT_NEAR(rest.center_W.y(), 0.06, 0.012);
  EXPECT_LT(rest.size_m.y(), 0.07);
  EXPECT_GT(rest.size_m.y(), 0.03);
  // LINE-MOD alone, its colour unverified, carves nothing.
  Detection unverified = cube;
  unverified.source = Source::kLinemod;
  const std::vector<Detection> kept = SplitSegmentsByRecognition(frame, {merged}, {unverified});
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].box_W.size_m, merged.box_W.size_m);
  // A segment the recognition explains whole stays.
  Detection alone = merged;
  alone.box_W = cube.box_W;
  EXPECT_EQ(SplitSegmentsByRecognition(frame, {alone}, {cube}).size(), 1u);
  EXPECT_EQ(SplitSegmentsByRecognition(frame, {alone}, {cube})[0].box_W.center_W,
            alone.box_W.center_W);
}

// A red box standing turned by 30 degrees at (1.2, 0) on the floor, a box of size `top` on
// it (moved by `shift` along the lower box's x) when its height is above 0: seen by a
// structured-light camera (noise of `seed`) from 0.8 m, the segment over both (its box as
// segmentation would fit it), and a red cube recognised at its foot (LINE-MOD's and H-S's
// detections of one match).
struct FootMatch {
  RgbdFrame frame;
  Detection segment;
  std::vector<Detection> recognised;
};
FootMatch CubeAtTheFootOf(const Eigen::Vector3d& size_m, const Eigen::Vector3d& top, unsigned seed,
                          double shift = 0.0) {
  const double yaw = 30.0 * M_PI / 180.0;
  rc::TestScene scene;
  rc::BoxShape base;
  base.bottom_center_W = Eigen::Vector3d(1.2, 0.0, 0.0);
  base.size_m = size_m;
  base.yaw_rad = yaw;
  scene.boxes.push_back(base);
  double height = size_m.z();
  if (top.z() > 0.0) {
    rc::BoxShape upper = base;
    upper.bottom_center_W +=
        Eigen::Vector3d(shift * std::cos(yaw), shift * std::sin(yaw), size_m.z());
    upper.size_m = top;
    scene.boxes.push_back(upper);
    height += top.z();
  }
  rc::RenderOptions noisy;
  noisy.depth_sigma_per_m2 = 1.425e-3;
  noisy.max_incidence_deg = 80.0;
  noisy.seed = seed;
  FootMatch m{
      rc::Render(scene, rc::XtionIntrinsics(),
                 rc::CameraPose(Eigen::Vector3d(0.3, 0.0, 0.8), 35.0 * M_PI / 180.0), noisy),
      {},
      {}};
  // The segment's box holds both boxes, in the lower one's yaw.
  double lo = -0.5 * size_m.x(), hi = 0.5 * size_m.x(), wide = size_m.y();
  if (top.z() > 0.0) {
    lo = std::min(lo, shift - 0.5 * top.x());
    hi = std::max(hi, shift + 0.5 * top.x());
    wide = std::max(wide, top.y());
  }
  const double mid = 0.5 * (lo + hi);
  m.segment = WholeImageSegment({1.2 + mid * std::cos(yaw), mid * std::sin(yaw), 0.5 * height},
                                {hi - lo, wide, height});
  m.segment.box_W.yaw_rad = yaw;
  Detection cube = RecognisedCube({1.2, 0.0, 0.03});
  cube.box_W.yaw_rad = yaw;
  cube.from = {0, 0};
  Detection twin = cube;
  twin.source = Source::kLinemod;
  m.recognised = {twin, cube};
  return m;
}

TEST(DropMatchesUnderAPrismTest, ACubeMatchedAtTheFootOfATallerBoxIsDroppedNotOneUnderABox) {
  for (unsigned seed : {1u, 2u, 3u}) {
    // A 6 x 6 x 9 cm box: its walls go on 3 cm past the cube's top.
    FootMatch column = CubeAtTheFootOf({0.06, 0.06, 0.09}, Eigen::Vector3d::Zero(), seed);
    std::vector<Rejection> why;
    DropMatchesUnderAPrism(column.frame, {column.segment}, &column.recognised, {}, &why);
    EXPECT_TRUE(column.recognised.empty()) << seed;
    ASSERT_EQ(why.size(), 1u) << seed;
    EXPECT_EQ(why[0].segment, 0);
    EXPECT_EQ(why[0].type, std::optional<std::string>("red_cube"));

    // A 6 cm cube with a 4 x 4 x 3 cm box of its colour on it: the walls step in 1 cm.
    FootMatch stack = CubeAtTheFootOf({0.06, 0.06, 0.06}, {0.04, 0.04, 0.03}, seed);
    DropMatchesUnderAPrism(stack.frame, {stack.segment}, &stack.recognised);
    EXPECT_EQ(stack.recognised.size(), 2u) << seed;

    // A 4.2 x 6 x 4.7 cm box on the cube: flush with two faces, 9 mm in from the others.
    FootMatch flush = CubeAtTheFootOf({0.06, 0.06, 0.06}, {0.042, 0.06, 0.047}, seed);
    DropMatchesUnderAPrism(flush.frame, {flush.segment}, &flush.recognised);
    EXPECT_EQ(flush.recognised.size(), 2u) << seed;

    // A cube of its colour on it, moved 3 cm along one side (resting across it and
    // another): flush with the faces along that side, its outline wider above the seam.
    FootMatch across = CubeAtTheFootOf({0.06, 0.06, 0.06}, {0.06, 0.06, 0.06}, seed, 0.03);
    DropMatchesUnderAPrism(across.frame, {across.segment}, &across.recognised);
    EXPECT_EQ(across.recognised.size(), 2u) << seed;

    // A 10.6 x 6 x 2.4 cm board of its colour on it, flush with three of its faces and
    // reaching 4.6 cm past the fourth, away from the camera (to a bridge's other support):
    // the walls seen go on, but the segment's footprint is no longer the cube's.
    FootMatch board = CubeAtTheFootOf({0.06, 0.06, 0.06}, {0.106, 0.06, 0.024}, seed, 0.023);
    DropMatchesUnderAPrism(board.frame, {board.segment}, &board.recognised);
    EXPECT_EQ(board.recognised.size(), 2u) << seed;

    // The cube alone: nothing rises past its top.
    FootMatch alone = CubeAtTheFootOf({0.06, 0.06, 0.06}, Eigen::Vector3d::Zero(), seed);
    DropMatchesUnderAPrism(alone.frame, {alone.segment}, &alone.recognised);
    EXPECT_EQ(alone.recognised.size(), 2u) << seed;
  }
  SplitByRecognitionParams bad;
  bad.prism_wall_tolerance_m = -0.001;
  FootMatch m = CubeAtTheFootOf({0.06, 0.06, 0.09}, Eigen::Vector3d::Zero(), 1);
  EXPECT_THROW(DropMatchesUnderAPrism(m.frame, {m.segment}, &m.recognised, bad),
               std::invalid_argument);
}

TEST(SettleRecognisedTest, ARecognisedObjectRestsOnTheTopUnderItWithinTheTolerance) {
  // A table plane at 0.72 m and a 1.8 cm plate on it (a segment, 0.72-0.738).
  SupportPlane table;
  table.d = -0.72;
  const Detection plate = WholeImageSegment({1.2, 0.0, 0.729}, {0.18, 0.18, 0.018});
  // A cube on the plate localised 1.2 cm low (its bottom at 0.726), its LINE-MOD and
  // H-S detections of one match; a cube beside the plate 8 mm high over the table; a
  // cube 3 cm over the plate (more than settle_max_m: left where it is).
  Detection on_plate = RecognisedCube({1.2, 0.0, 0.756});
  on_plate.from.match = 0;
  Detection on_plate_lm = on_plate;
  on_plate_lm.source = Source::kLinemod;
  Detection beside = RecognisedCube({1.5, 0.2, 0.758});
  beside.from.match = 1;
  Detection high = RecognisedCube({1.25, 0.05, 0.798});
  high.from.match = 2;
  std::vector<Detection> detections{plate, on_plate_lm, on_plate, beside, high};
  SettleRecognised({table}, SplitByRecognitionParams{}, &detections);
  EXPECT_NEAR(detections[0].box_W.center_W.z(), 0.729, 1e-12) << "segments stay";
  EXPECT_NEAR(detections[1].box_W.bottom_z(), 0.738, 1e-9);
  EXPECT_NEAR(detections[2].box_W.bottom_z(), 0.738, 1e-9) << "not on its own match";
  EXPECT_NEAR(detections[3].box_W.bottom_z(), 0.72, 1e-9);
  EXPECT_NEAR(detections[4].box_W.bottom_z(), 0.768, 1e-9);
  // A tolerance of 0 closes no gap; a box sunk into the top under it still rises onto it.
  SplitByRecognitionParams none;
  none.settle_max_m = 0.0;
  std::vector<Detection> kept{plate, on_plate, beside};
  SettleRecognised({table}, none, &kept);
  EXPECT_NEAR(kept[1].box_W.bottom_z(), 0.738, 1e-9);
  EXPECT_NEAR(kept[2].box_W.bottom_z(), 0.728, 1e-9);
}

TEST(SettleRecognisedTest, ACubeSunkHalfIntoTheCubeUnderItRestsOnItsTop) {
  // A tower of two 6 cm cubes: the lower one on the table (top 0.78), the upper one
  // localised 2.9 cm low, its bottom inside the lower one, its centre above that top.
  SupportPlane table;
  table.d = -0.72;
  Detection lower = RecognisedCube({1.2, 0.0, 0.75});
  lower.from.match = 0;
  Detection upper = RecognisedCube({1.205, 0.004, 0.781});
  upper.from.match = 1;
  std::vector<Detection> tower{lower, upper};
  SettleRecognised({table}, SplitByRecognitionParams{}, &tower);
  EXPECT_NEAR(tower[0].box_W.bottom_z(), 0.72, 1e-9);
  EXPECT_NEAR(tower[1].box_W.bottom_z(), 0.78, 1e-9);
  // A match LINE-MOD alone made (no H-S detection of its match) sunk that deep stays.
  Detection unverified = upper;
  unverified.source = Source::kLinemod;
  std::vector<Detection> guess{lower, unverified};
  SettleRecognised({table}, SplitByRecognitionParams{}, &guess);
  EXPECT_NEAR(guess[1].box_W.bottom_z(), 0.751, 1e-9);
  // 2.9 cm over it instead: a gap wider than settle_max_m stays.
  upper.box_W.center_W.z() = 0.839;
  std::vector<Detection> apart{lower, upper};
  SettleRecognised({table}, SplitByRecognitionParams{}, &apart);
  EXPECT_NEAR(apart[1].box_W.bottom_z(), 0.809, 1e-9);
  // A segment of the cube's own lower half holds nothing up: the cube, localised 5 mm
  // high, settles onto the table, not onto that half's top.
  Detection on_table = RecognisedCube({1.5, 0.2, 0.755});
  on_table.from.match = 2;
  const Detection lower_half = WholeImageSegment({1.5, 0.2, 0.735}, {0.06, 0.06, 0.03});
  std::vector<Detection> parts{lower_half, on_table};
  SettleRecognised({table}, SplitByRecognitionParams{}, &parts);
  EXPECT_NEAR(parts[1].box_W.bottom_z(), 0.72, 1e-9);
}

TEST(SettleRecognisedTest, APlaneHoldsUpOnlyWhatStandsInItsExtent) {
  // The table, and the top of a 15 cm can seen as a plane 25 cm from a pin.
  SupportPlane table;
  table.d = -0.72;
  table.hull_W = {{0.8, -0.4}, {1.8, -0.4}, {1.8, 0.4}, {0.8, 0.4}};
  SupportPlane can_top;
  can_top.d = -0.87;
  can_top.hull_W = {{1.01, 0.01}, {1.09, 0.01}, {1.09, 0.09}, {1.01, 0.09}};
  // A 30 cm pin localised 5 mm high, its centre over the can top's height but not over
  // the can; a cube localised 5 mm high on the can.
  Detection pin = RecognisedCube({1.30, 0.12, 0.875});
  pin.box_W.size_m = {0.09, 0.09, 0.30};
  pin.from.match = 0;
  Detection on_can = RecognisedCube({1.05, 0.05, 0.905});
  on_can.from.match = 1;
  std::vector<Detection> detections{pin, on_can};
  SettleRecognised({table, can_top}, SplitByRecognitionParams{}, &detections);
  EXPECT_NEAR(detections[0].box_W.bottom_z(), 0.72, 1e-9) << "the pin stands on the table";
  EXPECT_NEAR(detections[1].box_W.bottom_z(), 0.87, 1e-9) << "the cube stands on the can";
}

TEST(SettleRecognisedTest, ABlockSeenOverItsOwnSegmentDoesNotRiseOntoIt) {
  SupportPlane table;
  table.d = -0.72;
  // A cube localised 2.4 cm high (bottom 0.744), over a 5.1 cm segment (top 0.771) that
  // the camera sees where it sees the cube: the cube's own pixels. It stays, 2.4 cm over
  // the table, more than settle_max_m.
  Detection cube = RecognisedCube({1.6, 0.05, 0.774});
  cube.from.match = 0;
  cube.roi = cv::Rect(300, 100, 40, 40);
  Detection own = WholeImageSegment({1.592, 0.051, 0.7455}, {0.058, 0.058, 0.051});
  own.roi = cv::Rect(302, 104, 36, 38);
  std::vector<Detection> seen{own, cube};
  SettleRecognised({table}, SplitByRecognitionParams{}, &seen);
  EXPECT_NEAR(seen[1].box_W.bottom_z(), 0.744, 1e-9);
  // The same solid seen under the cube in the image, its pixels not the cube's: the cube
  // is sunk half into it, and rises onto its top.
  Detection under = own;
  under.roi = cv::Rect(302, 136, 36, 30);
  std::vector<Detection> tower{under, cube};
  SettleRecognised({table}, SplitByRecognitionParams{}, &tower);
  EXPECT_NEAR(tower[1].box_W.bottom_z(), 0.771, 1e-9);
}

TEST(SplitSegmentsTest, ABlockRecognisedOnASegmentLeavesTheSegmentWhole) {
  rc::TestScene scene;
  scene.boxes.push_back(rc::Cube(1.5, 0.0, 0.0, rc::kBlue));
  scene.boxes.push_back(rc::Cube(1.5, 0.0, 0.06, rc::kRed));
  const RgbdFrame frame = rc::Render(scene, rc::XtionIntrinsics(), rc::RobotCameraPose());
  const SegmentResult seg = Segment(frame);
  ASSERT_EQ(seg.objects.size(), 2u);
  Detection top;
  top.source = Source::kLinemodHs;
  top.type = "red_cube";
  top.box_W.center_W = Eigen::Vector3d(1.5, 0.0, 0.09);
  top.box_W.size_m = Eigen::Vector3d::Constant(0.06);
  // The recognised top, inflated, reaches into the lower block's top centimetre; the
  // lower block's segment stays as segmentation fitted it.
  const std::vector<Detection> out = SplitSegmentsByRecognition(frame, seg.objects, {top});
  ASSERT_EQ(out.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(out[k].box_W.center_W, seg.objects[k].box_W.center_W) << k;
    EXPECT_EQ(out[k].box_W.size_m, seg.objects[k].box_W.size_m) << k;
  }
  SplitByRecognitionParams bad;
  bad.slab_fraction = 1.0;
  EXPECT_THROW(SplitSegmentsByRecognition(frame, seg.objects, {top}, bad), std::invalid_argument);
}

TEST(SplitSegmentsTest, AThinPlateUnderARecognisedBlockIsAnObjectASkinIsNot) {
  // A red block on a red 16 x 16 x 1.5 cm plate on the floor, one segment over both. The
  // plate left after carving the block is 1.5 cm thick (thinner than a skin may be), but
  // reaches 5 cm beyond the block: an object. Carving a box 1 cm smaller than
  // the block (its misfit) leaves skins of its faces, within 2 cm of it: not an object.
  rc::TestScene scene;
  rc::BoxShape plate;
  plate.bottom_center_W = Eigen::Vector3d(1.2, 0.0, 0.0);
  plate.size_m = Eigen::Vector3d(0.16, 0.16, 0.015);
  plate.colours = {rc::kRed};
  scene.boxes.push_back(plate);
  scene.boxes.push_back(rc::Cube(1.2, 0.0, 0.015, rc::kRed));
  const RgbdFrame frame = rc::Render(scene, rc::XtionIntrinsics(),
                                     rc::CameraPose(Eigen::Vector3d(0.3, 0.0, 0.8), 35.0 * M_PI / 180.0));
  const Detection merged = WholeImageSegment({1.2, 0.0, 0.0375}, {0.16, 0.16, 0.075});
  const Detection block = RecognisedCube({1.2, 0.0, 0.045});
  const std::vector<Detection> out = SplitSegmentsByRecognition(frame, {merged}, {block});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_GT(out[0].box_W.size_m.x(), 0.12);
  EXPECT_GT(out[0].box_W.size_m.y(), 0.12);
  EXPECT_LE(out[0].box_W.top_z(), 0.02);

  // The block alone on the floor, recognised 1.8 cm too far from the camera: its front
  // face, 8 mm outside the inflated carve, is a skin along it, and the segment stays whole.
  rc::TestScene alone;
  alone.boxes.push_back(rc::Cube(1.2, 0.0, 0.0, rc::kRed));
  const RgbdFrame frame2 = rc::Render(alone, rc::XtionIntrinsics(),
                                      rc::CameraPose(Eigen::Vector3d(0.3, 0.0, 0.8), 35.0 * M_PI / 180.0));
  const Detection seg = WholeImageSegment({1.2, 0.0, 0.03}, {0.08, 0.08, 0.06});
  const Detection misfit = RecognisedCube({1.218, 0.0, 0.03});
  const std::vector<Detection> kept = SplitSegmentsByRecognition(frame2, {seg}, {misfit});
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].box_W.size_m, seg.box_W.size_m);
}

// The colours a model shows, as Recogniser::shapes() gives them: the histogram of a
// rendered view, scaled to a largest bin of 1.
cv::Mat ModelColours(const rc::Rgb& colour) {
  rc::TestScene scene;
  scene.floor = false;
  scene.boxes.push_back(rc::Cube(1.5, 0.0, 0.0, colour));
  const RgbdFrame f = rc::Render(scene, rc::XtionIntrinsics(), rc::RobotCameraPose());
  cv::Mat mask = f.depth() > 0.0f;
  cv::Mat hist = HsHistogram(f.rgb(), mask, TemplateParams{});
  double top = 0.0;
  cv::minMaxLoc(hist, nullptr, &top);
  return hist / top;
}

std::vector<ModelShape> BlockAndBallModels() {
  return {{"red_cube", Eigen::Vector3d::Constant(0.06), false, ModelColours(rc::kRed)},
          {"red_ball", Eigen::Vector3d(0.1, 0.1, 0.1), true, ModelColours(rc::kRed)}};
}

class StackedCopiesTest : public ::testing::Test {
 protected:
  // Two red cubes stacked square on the floor, rendered, and the one segment that
  // segmentation makes of them (SegmentTest.AlignedSameColourTowerStaysOneDetection).
  void SetUp() override {
    rc::TestScene scene;
    scene.boxes.push_back(rc::Cube(1.5, 0.0, 0.0, rc::kRed));
    scene.boxes.push_back(rc::Cube(1.5, 0.0, 0.06, rc::kRed));
    frame_ = std::make_unique<RgbdFrame>(
        rc::Render(scene, rc::XtionIntrinsics(), rc::RobotCameraPose()));
    const SegmentResult seg = Segment(*frame_);
    ASSERT_EQ(seg.objects.size(), 1u);
    tower_ = seg.objects[0];
    ASSERT_NEAR(tower_.box_W.size_m.z(), 0.12, 0.005);
  }
  std::unique_ptr<RgbdFrame> frame_;
  Detection tower_;
};

TEST_F(StackedCopiesTest, TwoCopiesOfAModelBecomeTwoStackedSegments) {
  const std::vector<Detection> out = SplitStackedCopies(*frame_, {tower_}, BlockAndBallModels());
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].box_W.center_W.z(), 0.03, 0.005);
  EXPECT_NEAR(out[1].box_W.center_W.z(), 0.09, 0.005);
  for (const Detection& d : out) {
    EXPECT_NEAR(d.box_W.size_m.z(), 0.06, 0.003);
    EXPECT_NEAR(d.box_W.center_W.x(), tower_.box_W.center_W.x(), 1e-9);
    EXPECT_EQ(d.source, Source::kSegmentation);
    EXPECT_FALSE(d.type.has_value());
    EXPECT_EQ(d.roi & tower_.roi, d.roi);  // within the segment's region
  }
  // Image rows grow downwards: the upper copy's region starts higher, the lower ends lower.
  EXPECT_LT(out[1].roi.y, out[0].roi.y);
  EXPECT_GT(out[0].roi.br().y, out[1].roi.br().y);
}

TEST_F(StackedCopiesTest, TheTowerSeenWholeIsNotTopHiddenButAHeightThatIsOnlyABoundCountsNoCopies) {
  EXPECT_FALSE(tower_.top_hidden) << "nothing nearer beside it";
  Detection bound = tower_;
  bound.top_hidden = true;  // as of a pin's body beside a nearer pin
  EXPECT_EQ(SplitStackedCopies(*frame_, {bound}, BlockAndBallModels()).size(), 1u);
}

TEST_F(StackedCopiesTest, ASegmentOfAnotherColourStaysWhole) {
  std::vector<ModelShape> models = BlockAndBallModels();
  for (ModelShape& m : models) m.colours = ModelColours(rc::kBlue);
  EXPECT_EQ(SplitStackedCopies(*frame_, {tower_}, models).size(), 1u);
}

TEST_F(StackedCopiesTest, AModelOfTheSegmentsOwnSizeKeepsItWhole) {
  std::vector<ModelShape> models = BlockAndBallModels();
  models.push_back({"tall_box", Eigen::Vector3d(0.06, 0.06, 0.12), false, ModelColours(rc::kRed)});
  EXPECT_EQ(SplitStackedCopies(*frame_, {tower_}, models).size(), 1u);
}

TEST_F(StackedCopiesTest, OneCopyOrAWiderSegmentOrABodyOfRevolutionIsNotSplit) {
  Detection one = tower_;
  one.box_W.size_m.z() = 0.06;
  Detection wide = tower_;
  wide.box_W.size_m.x() = wide.box_W.size_m.y() = 0.14;
  EXPECT_EQ(SplitStackedCopies(*frame_, {one, wide}, BlockAndBallModels()).size(), 2u);
  std::vector<ModelShape> balls = BlockAndBallModels();
  balls.erase(balls.begin());
  balls[0].size_m = Eigen::Vector3d::Constant(0.06);  // a ball as large as a block
  EXPECT_EQ(SplitStackedCopies(*frame_, {tower_}, balls).size(), 1u);
}

TEST_F(StackedCopiesTest, ASegmentNarrowerThanTheModelIsNoStackOfIt) {
  // A red 20 x 15 x 6 cm model: the tower is twice its height, of its colour and no
  // larger, but its 6 cm is far short of the model's 20 cm: no copy of it is there.
  std::vector<ModelShape> models = {
      {"red_plank", Eigen::Vector3d(0.15, 0.20, 0.06), false, ModelColours(rc::kRed)}};
  EXPECT_EQ(SplitStackedCopies(*frame_, {tower_}, models).size(), 1u);
  models[0].size_m = Eigen::Vector3d(0.06, 0.09, 0.06);  // within the tolerance of 4 cm
  EXPECT_EQ(SplitStackedCopies(*frame_, {tower_}, models).size(), 2u);
}

TEST(StackedCopiesParamsTest, BadParametersThrow) {
  const RgbdFrame frame = rc::Render(rc::TestScene{}, rc::XtionIntrinsics(), rc::RobotCameraPose());
  StackedCopiesParams p;
  p.max_copies = 1;
  EXPECT_THROW(SplitStackedCopies(frame, {}, {}, p), std::invalid_argument);
}

}  // namespace
}  // namespace scenecheck::perception
