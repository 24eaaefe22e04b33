// The evaluations on small, physically decided cases: the outcome of the physics is
// known (a centred block stays, a block 1.5 x past its tipping point falls), so these
// tests check both the harness's bookkeeping and the stack's predictions.

#include "scenecheck/harness/eval.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "project_catalog.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/ground_truth.h"
#include "scenecheck/sim/scene.h"

namespace scenecheck::harness {
namespace {

TEST(EvalStabilityTest, CentredStaysAndFarPastTippingFalls) {
  StabilityEvalOptions options;
  options.offsets_per_axis = 2;  // centred, and 1.5 x the tipping offset
  const StabilityReport report = EvalStability(ProjectCatalog(), options);
  ASSERT_EQ(report.cases.size(), 16u);  // 4 pairs x 2 axes x 2 offsets
  for (const StabilityCase& c : report.cases) {
    const bool centred = c.offset_m == 0.0;
    EXPECT_EQ(c.physics_stable, centred) << c.pair << ' ' << c.axis << ' ' << c.offset_m;
    EXPECT_TRUE(c.oracle_consistent) << c.pair << ' ' << c.axis << ' ' << c.offset_m;
    EXPECT_FALSE(c.in_band);
    // A centred top is perceived on its bottom, and predicted stable. On an equal block
    // it hides the bottom's whole top face: segmentation sees only the front face (a box
    // ~1 cm deep), which the KB completes away from the camera to the recognised model.
    if (centred) {
      EXPECT_TRUE(c.perceived_on) << c.pair << ' ' << c.axis;
      EXPECT_TRUE(c.predicted_stable) << c.pair << ' ' << c.axis;
    }
    // Far past the tipping point nothing may be predicted stable.
    if (!centred) {
      EXPECT_FALSE(c.predicted_stable) << c.pair << ' ' << c.axis;
    }
  }
  EXPECT_EQ(report.outside_band(), 16);
}

TEST(EvalStabilityTest, TwoJobsGiveTheReportOfOne) {
  StabilityEvalOptions options;
  options.offsets_per_axis = 3;
  options.frames = 2;
  const std::string one = ToJson(EvalStability(ProjectCatalog(), options));
  options.jobs = 2;
  std::vector<std::string> order;  // the cases reach on_case in their order
  options.on_case = [&](const StabilityCase& c) {
    order.push_back(c.pair + c.axis + std::to_string(c.offset_m));
  };
  const StabilityReport two = EvalStability(ProjectCatalog(), options);
  EXPECT_EQ(ToJson(two), one);
  ASSERT_EQ(order.size(), two.cases.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    EXPECT_EQ(order[i],
              two.cases[i].pair + two.cases[i].axis + std::to_string(two.cases[i].offset_m));
  }
  options.jobs = 0;
  EXPECT_THROW(EvalStability(ProjectCatalog(), options), std::invalid_argument);
}

TEST(EvalConsistencyTest, RemovedAndOutOfViewTrialsPass) {
  ConsistencyEvalOptions options;
  options.trials = 1;
  options.criteria = {"removed", "out_of_view"};
  const ConsistencyReport report = EvalConsistency(ProjectCatalog(), options);
  ASSERT_EQ(report.trials.size(), 2u);
  for (const ConsistencyTrial& t : report.trials) {
    EXPECT_TRUE(t.passed) << t.criterion;
  }
  const auto summary = report.Summary();
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(std::get<0>(summary[0]), "removed");
  EXPECT_EQ(std::get<1>(summary[0]), 1);
}

// Every criterion's scenario can be built and run (each trial is a generated scene).
TEST(EvalConsistencyTest, EveryCriterionRunsAndScoresItsCheckFrames) {
  ConsistencyEvalOptions options;
  options.trials = 1;
  options.criteria = {"touching", "manipulation", "unknown"};
  const ConsistencyReport report = EvalConsistency(ProjectCatalog(), options);
  ASSERT_EQ(report.trials.size(), 3u);
  for (const ConsistencyTrial& t : report.trials) {
    EXPECT_GT(t.objects.truth, 0) << t.criterion;  // check frames were scored
    EXPECT_EQ(t.passed, t.expectations_held && t.belief_equals_truth) << t.criterion;
  }
  const std::vector<int> h = report.AgreementHistogram();
  EXPECT_EQ(h[0] + h[1] + h[2] + h[3], 3);
}

// Trials run on several threads come back in their order, each as one thread runs it.
TEST(EvalConsistencyTest, TheReportIsTheSameForAnyNumberOfJobs) {
  ConsistencyEvalOptions options;
  options.trials = 2;
  options.criteria = {"removed", "added"};
  std::vector<std::string> order;
  options.on_trial = [&](const ConsistencyTrial& t) {
    order.push_back(t.criterion + std::to_string(t.trial));
  };
  const std::string one = ToJson(EvalConsistency(ProjectCatalog(), options));
  EXPECT_EQ(order, (std::vector<std::string>{"removed0", "removed1", "added0", "added1"}));
  order.clear();
  options.jobs = 2;
  const std::string two = ToJson(EvalConsistency(ProjectCatalog(), options));
  EXPECT_EQ(two, one);
  EXPECT_EQ(order, (std::vector<std::string>{"removed0", "removed1", "added0", "added1"}));
  options.jobs = 0;
  EXPECT_THROW(EvalConsistency(ProjectCatalog(), options), std::invalid_argument);
}

// Trials on several threads, each with its own camera and pipeline, come back in their
// order and as one thread finds them (the times aside).
TEST(EvalRecognitionTest, TheTablesAreTheSameForAnyNumberOfJobs) {
  RecognitionEvalOptions options;
  options.trials = 3;
  options.types = {"red_block", "blue_pin"};
  auto found = [](const RecognitionReport& r) {
    std::vector<std::string> out;
    for (const RecognitionTrial& t : r.trials) {
      std::string line = t.truth + std::to_string(t.trial) + ":" + std::to_string(t.segments);
      for (const std::string& type : t.linemod) line += " " + type;
      line += " |";
      for (const std::string& type : t.linemod_hs) line += " " + type;
      out.push_back(line);
    }
    return out;
  };
  const RecognitionReport one = EvalRecognition(ProjectCatalog(), options);
  options.jobs = 2;
  const RecognitionReport two = EvalRecognition(ProjectCatalog(), options);
  ASSERT_EQ(one.trials.size(), 6u);
  EXPECT_EQ(found(two), found(one));
  EXPECT_EQ(two.trials[0].truth, "red_block");
  EXPECT_EQ(two.trials[5].truth, "blue_pin");
  options.jobs = 65;
  EXPECT_THROW(EvalRecognition(ProjectCatalog(), options), std::invalid_argument);
}

TEST(EvalConsistencyTest, UnknownCriterionIsAnError) {
  ConsistencyEvalOptions options;
  options.trials = 1;
  options.criteria = {"levitation"};
  EXPECT_THROW(EvalConsistency(ProjectCatalog(), options), std::invalid_argument);
}

TEST(EvalRelationsTest, ScoresCountEveryFactOnce) {
  RelationsEvalOptions options;
  options.scenes = 3;  // one of each kind
  options.frames = 10;
  options.settle_frames = 8;  // frames 9 and 10 of each scene are scored
  const RelationsReport report = EvalRelations(ProjectCatalog(), options);
  EXPECT_EQ(report.scenes, 3);
  EXPECT_EQ(report.accepted.frames, 3 * 2);
  EXPECT_EQ(report.accepted.objects.truth, 3 * 2 * 5);  // every object of every scored frame
  EXPECT_EQ(report.first_draw.scenes, 3);
  bool has_on = false, has_clear = false;
  for (const auto& [name, s] : report.predicates()) {
    EXPECT_GE(s.precision(), 0.0);
    EXPECT_LE(s.recall(), 1.0);
    has_on = has_on || name == "on";
    has_clear = has_clear || name == "clear";
    if (name == "clear") {
      // Every object of the three scenes (5 each) that nothing stands on is clear in
      // truth: at least the free scene's five, in each of the two scored frames.
      EXPECT_GE(s.tp + s.fn, 2 * 5);
    }
  }
  EXPECT_TRUE(has_on);
  EXPECT_TRUE(has_clear);
}

// Scenes run on several threads are scored, and reported to on_scene, in their order:
// the report is the one a single thread gives, to the byte.
TEST(EvalRelationsTest, TheReportIsTheSameForAnyNumberOfJobs) {
  RelationsEvalOptions options;
  options.mix = "broad";
  options.scenes = 4;
  options.frames = 6;
  options.settle_frames = 4;
  std::vector<std::string> order;
  options.on_scene = [&](int i, const std::string& kind, const std::vector<std::string>& missing,
                         const std::vector<std::string>& unexpected) {
    order.push_back(std::to_string(i) + kind + std::to_string(missing.size()) + "/" +
                    std::to_string(unexpected.size()));
  };
  const std::string one = ToJson(EvalRelations(ProjectCatalog(), options));
  const std::vector<std::string> one_order = order;
  order.clear();
  options.jobs = 3;
  const std::string three = ToJson(EvalRelations(ProjectCatalog(), options));
  EXPECT_EQ(three, one);
  EXPECT_EQ(order, one_order);
  ASSERT_EQ(order.size(), 4u);
  EXPECT_EQ(order[0].substr(0, 1), "0");
  EXPECT_EQ(order[3].substr(0, 1), "3");
}

TEST(EvalRelationsTest, JobsOutsideOneToSixtyFourAreAnError) {
  RelationsEvalOptions options;
  options.scenes = 3;
  for (int jobs : {0, -1, 65}) {
    options.jobs = jobs;
    EXPECT_THROW(EvalRelations(ProjectCatalog(), options), std::invalid_argument) << jobs;
  }
}

// Generated scenes in which the KB once disagreed with the physical truth at the last
// frame, kept as scene files (scenes/regressions/, each says what went wrong). Each must
// now agree on every compared fact at the last frame (eq. 9's 5 mm boundary band left
// out, as the relations protocol does).
TEST(EvalRelationsTest, OnceFailingScenesAgreeWithTruth) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(SCENECHECK_REGRESSIONS)) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 11u);
  for (const auto& file : files) {
    const sim::SceneDescription scene = sim::LoadScene(file.string(), ProjectCatalog());
    std::vector<std::string> boundary;
    RunOptions run;
    run.on_capture = [&](const FrameRecord&, const sim::CapturedFrame& cap,
                         const perception::CameraIntrinsics&) {
      boundary = sim::BoundaryNearPairs(cap.objects, cap.facts, 0.005);
    };
    const RunResult result = RunScenario(scene, ProjectCatalog(), run);
    const FrameRecord& last = result.frames.back();
    auto outside_band = [&](const std::vector<std::string>& facts) {
      std::vector<std::string> out;
      for (const auto& f : facts) {
        if (std::find(boundary.begin(), boundary.end(), f) == boundary.end()) out.push_back(f);
      }
      return out;
    };
    EXPECT_THAT(outside_band(last.missing), ::testing::IsEmpty()) << file.filename();
    EXPECT_THAT(outside_band(last.unexpected), ::testing::IsEmpty()) << file.filename();
  }
}

// Scenes the stack still gets partly wrong (scenes/open/, each says what and why): the
// facts their expectations name hold, though others do not yet.
TEST(EvalRelationsTest, OpenScenesKeepTheirExpectations) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(SCENECHECK_OPEN_SCENES)) {
    if (e.path().extension() != ".yaml") continue;
    const sim::SceneDescription scene = sim::LoadScene(e.path().string(), ProjectCatalog());
    ASSERT_FALSE(scene.expects.empty()) << e.path().filename();
    const RunResult result = RunScenario(scene, ProjectCatalog(), RunOptions{});
    EXPECT_TRUE(result.ok) << e.path().filename();
    ++n;
  }
  EXPECT_GE(n, 2);
}

}  // namespace
}  // namespace scenecheck::harness
