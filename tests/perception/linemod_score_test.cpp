// LINE-MOD's similarity scored again at one place (perception/src/linemod_score.h): the
// figure cv::linemod's own search gives its matches, on ray-cast cubes with depth noise.

#include "linemod_score.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/rgbd/linemod.hpp>
#include <vector>

#include "test_scene.h"

namespace scenecheck::perception::internal {
namespace {

namespace rc = raycast;
namespace lm = cv::linemod;
constexpr float kThreshold = 40.0f;  // low, for matches of many scores

std::vector<cv::Mat> Sources(const RgbdFrame& f) {
  cv::Mat depth_mm;
  f.depth().convertTo(depth_mm, CV_16U, 1000.0);
  return {f.rgb().clone(), depth_mm};
}

// A detector as recognition builds one (colour gradients and normals, T = 4 and 8) with
// three templates: a red cube alone, turned by 0, 0.3 and 0.6 rad, seen by the robot's camera.
cv::Ptr<lm::Detector> CubeDetector() {
  std::vector<cv::Ptr<lm::Modality>> modalities{cv::makePtr<lm::ColorGradient>(10.0f, 63, 55.0f),
                                                cv::makePtr<lm::DepthNormal>(2000, 50, 63, 2)};
  auto detector = cv::makePtr<lm::Detector>(modalities, std::vector<int>{4, 8});
  for (const double yaw : {0.0, 0.3, 0.6}) {
    rc::TestScene cube;
    cube.floor = false;
    cube.boxes.push_back(rc::Cube(1.2, 0.0, rc::kTableTopZ, rc::kRed, yaw));
    const RgbdFrame view = rc::Render(cube, rc::XtionIntrinsics(), rc::RobotCameraPose());
    cv::Mat mask;
    cv::compare(view.depth(), 0.0, mask, cv::CMP_GT);
    EXPECT_GE(detector->addTemplate(Sources(view), "cube", mask), 0);
  }
  return detector;
}

TEST(LineModScoreTest, ScoresEachMatchAsLineModsSearchDid) {
  const cv::Ptr<lm::Detector> detector = CubeDetector();
  // Two cubes on the table, one turned a little, with depth noise.
  rc::TestScene scene = rc::TableScene();
  scene.boxes.push_back(rc::Cube(1.25, 0.12, rc::kTableTopZ, rc::kRed, 0.3));
  scene.boxes.push_back(rc::Cube(1.1, -0.15, rc::kTableTopZ, rc::kRed, 0.45));
  rc::RenderOptions noisy;
  noisy.depth_sigma_per_m2 = 0.002;
  noisy.seed = 3;
  const std::vector<cv::Mat> sources =
      Sources(rc::Render(scene, rc::XtionIntrinsics(), rc::RobotCameraPose(), noisy));
  std::vector<lm::Match> matches;
  detector->match(sources, kThreshold, matches);
  ASSERT_GE(matches.size(), 10u);

  SpreadOrientations orientations;
  orientations.Compute(*detector, sources);
  for (const lm::Match& m : matches) {
    const std::vector<lm::Template>& templates = detector->getTemplates(m.class_id, m.template_id);
    EXPECT_FLOAT_EQ(orientations.Similarity(templates, {m.x, m.y}), m.similarity)
        << "at " << m.x << ", " << m.y;
    // Off the grid by (1, 2) px, the best of the four nearest places the search could
    // report is that match's place or one better.
    cv::Point at;
    EXPECT_GE(orientations.BestNear(templates, {m.x + 1, m.y + 2}, &at), m.similarity);
    EXPECT_EQ((at.x - m.x) % detector->getT(0), 0);
    EXPECT_EQ((at.y - m.y) % detector->getT(0), 0);
    // Computed in the area those scores read only, they are the same.
    SpreadOrientations local;
    const cv::Rect area = ScoredArea(*detector, templates, {m.x + 1, m.y + 2});
    local.Compute(*detector, sources, area);
    EXPECT_FLOAT_EQ(local.Similarity(templates, {m.x, m.y}), m.similarity);
    cv::Point at_local;
    EXPECT_FLOAT_EQ(local.BestNear(templates, {m.x + 1, m.y + 2}, &at_local),
                    orientations.BestNear(templates, {m.x + 1, m.y + 2}, &at));
    EXPECT_EQ(at_local, at);
  }

  // An area outside the image (a recalled match that lies outside the region asked)
  // scores nothing, there or anywhere.
  SpreadOrientations outside;
  outside.Compute(*detector, sources, cv::Rect(700, 500, 60, 60));
  EXPECT_EQ(outside.Similarity(detector->getTemplates("cube", 0), {matches[0].x, matches[0].y}),
            0.0f);
  EXPECT_EQ(outside.Similarity(detector->getTemplates("cube", 0), {710, 510}), 0.0f);

  // Where the search found nothing (on the bare table and the floor, 150 px and more from
  // every match), no template scores over the threshold.
  int far_places = 0;
  for (int y = 1; y + 80 < 480; y += 16) {
    for (int x = 1; x + 80 < 640; x += 16) {
      bool far = true;
      for (const lm::Match& m : matches) far = far && std::hypot(x - m.x, y - m.y) > 150.0;
      if (!far) continue;
      ++far_places;
      for (int id = 0; id < 3; ++id) {
        EXPECT_LT(orientations.Similarity(detector->getTemplates("cube", id), {x, y}), kThreshold)
            << "template " << id << " at " << x << ", " << y;
      }
    }
  }
  EXPECT_GE(far_places, 100);
}

TEST(LineModScoreTest, RepeatedMatchesAreDroppedAndTheOrderKept) {
  std::vector<lm::Match> m{{10, 20, 90.0f, "a", 1}, {10, 20, 90.0f, "b", 1},
                           {10, 20, 88.0f, "a", 1}, {14, 20, 85.0f, "a", 1},
                           {10, 20, 80.0f, "a", 2}, {14, 20, 70.0f, "a", 1}};
  DropRepeatedMatches(&m);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].class_id, "a");
  EXPECT_EQ(m[0].similarity, 90.0f);
  EXPECT_EQ(m[1].class_id, "b");
  EXPECT_EQ(m[2].x, 14);
  EXPECT_EQ(m[2].similarity, 85.0f);
  EXPECT_EQ(m[3].template_id, 2);
}

}  // namespace
}  // namespace scenecheck::perception::internal
