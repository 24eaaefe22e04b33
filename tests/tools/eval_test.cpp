// The evaluations on small, physically decided cases: the outcome of the physics is
// known (a centred block stays, a block 1.5 x past its tipping point falls), so these
// tests check both the harness's bookkeeping and the stack's predictions.

#include "scenecheck/harness/eval.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "scenecheck/sim/catalog.h"

namespace scenecheck::harness {
namespace {

const sim::Catalog& ProjectCatalog() {
  static const sim::Catalog catalog =
      sim::Catalog::Load(std::string(SCENECHECK_SOURCE_DIR) + "/meshes/catalog.yaml");
  return catalog;
}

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
  const RelationsReport report = EvalRelations(ProjectCatalog(), options);
  EXPECT_EQ(report.scenes, 3);
  bool has_on = false, has_clear = false;
  for (const auto& [name, s] : report.predicates) {
    EXPECT_GE(s.precision(), 0.0);
    EXPECT_LE(s.recall(), 1.0);
    has_on = has_on || name == "on";
    has_clear = has_clear || name == "clear";
    if (name == "clear") {
      // Every object of the three scenes (5 each) that nothing stands on is clear in
      // truth: at least the free scene's five.
      EXPECT_GE(s.tp + s.fn, 5);
    }
  }
  EXPECT_TRUE(has_on);
  EXPECT_TRUE(has_clear);
}

// Generated scenes (seed, index of the 30-scene set unless said) in which the KB once
// disagreed with the physical truth at the last frame. Each must now agree on every
// predicate.
TEST(EvalRelationsTest, OnceFailingScenesAgreeWithTruth) {
  struct Case {
    std::uint64_t seed;
    int scene;
    const char* what;
    int scenes = 30;
  };
  const Case cases[] = {
      {4, 17, "a black box typed as the taller striped box: near its neighbours"},
      {4, 27, "a near pin matched at the scale of the objects behind it: a floating block"},
      {5, 16, "a near pin beside a farther box: matched at the box's scale"},
      {4, 21, "a block behind a box, the far table read in patches: its foot on the floor"},
      {2, 20, "a pin behind a box, its foot level with the box's top: taken to rest on it"},
      {4, 16, "a pin just behind a box's corner: read as blocks on its body"},
      {1, 261,
       "a far box read without its top in its first frames: the guess outweighed "
       "what was seen",
       300},
  };
  for (const Case& c : cases) {
    RelationsEvalOptions options;
    options.seed = c.seed;
    options.scenes = c.scenes;
    options.only = c.scene;
    const RelationsReport report = EvalRelations(ProjectCatalog(), options);
    for (const auto& [name, s] : report.predicates) {
      EXPECT_EQ(s.fp, 0) << "seed " << c.seed << " scene " << c.scene << " (" << c.what
                         << "): false " << name;
      EXPECT_EQ(s.fn, 0) << "seed " << c.seed << " scene " << c.scene << " (" << c.what
                         << "): missed " << name;
    }
  }
}

}  // namespace
}  // namespace scenecheck::harness
