// The robot acts on its belief: the gripper goes where the KB believes an object is and
// closes on whatever is physically there; the KB is told the gripper's pose, never an
// object's true pose. Belief errors are injected (RunOptions::belief_shifts) and the
// physics decides what follows.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"
#include "project_catalog.h"

namespace scenecheck::harness {
namespace {

using ::testing::HasSubstr;

// Look, pick a, place it at (1.10, -0.20) on the table.
sim::SceneDescription PickAndPlace(const std::string& expect_extra = "") {
  return sim::ParseScene(R"yaml(name: act
seed: 3
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
  - {id: b, type: blue_block, xyz: [1.25, 0.22, 0.72]}
steps:
  - observe: 10
  - {pick: a, observe: 3}
  - {place: a, xyz: [1.10, -0.20, 0.72], observe: 10}
expect:
  - {after: 3, holds: ["on_table(a)", "handempty"]}
)yaml" + expect_extra,
                         "act.yaml", ProjectCatalog());
}

const TruthRecord& TruthOf(const FrameRecord& f, const std::string& id) {
  return *std::find_if(f.truth_objects.begin(), f.truth_objects.end(),
                       [&](const TruthRecord& t) { return t.id == id; });
}

const ObjectRecord* BeliefNamed(const FrameRecord& f, const std::string& id) {
  for (const ObjectRecord& o : f.objects) {
    if (o.id == id) return &o;
  }
  return nullptr;
}

const ObjectRecord* BeliefOfKbId(const FrameRecord& f, int kb_id) {
  for (const ObjectRecord& o : f.objects) {
    if (o.kb_id == kb_id) return &o;
  }
  return nullptr;
}

// The last frame of step `step`.
const FrameRecord& LastOf(const RunResult& r, int step) {
  const FrameRecord* last = nullptr;
  for (const FrameRecord& f : r.frames) {
    if (f.step == step) last = &f;
  }
  return *last;
}

TEST(ActingOnBeliefTest, AGraspOffTheCentreCarriesTheObjectOffTheGripper) {
  for (const double shift : {0.0, 0.01}) {
    RunOptions options;
    options.belief_shifts.push_back({2, "a", Eigen::Vector3d(0.0, shift, 0.0)});
    const RunResult r = RunScenario(PickAndPlace(), ProjectCatalog(), options);
    EXPECT_TRUE(r.ok) << shift;
    EXPECT_TRUE(r.failures.empty()) << shift;
    // The KB was told the gripper's pose: where it believed a (+ the injected error).
    const ObjectRecord* before = BeliefNamed(LastOf(r, 1), "a");
    ASSERT_TRUE(before);
    const ObjectRecord* at_pick = BeliefOfKbId(r.frames[LastOf(r, 1).frame + 1], before->kb_id);
    ASSERT_TRUE(at_pick);
    EXPECT_NEAR((at_pick->xyz_m - before->xyz_m - Eigen::Vector3d(0, shift, 0)).norm(), 0.0, 1e-9)
        << shift;
    // Placed by the gripper at the named spot, a lands off it by the grasp offset.
    const TruthRecord& a = TruthOf(r.frames.back(), "a");
    EXPECT_NEAR(a.xyz_m.x(), 1.10, 0.004) << shift;
    EXPECT_NEAR(a.xyz_m.y(), -0.20 - shift, 0.004) << shift;
  }
}

TEST(ActingOnBeliefTest, ABeliefThreeCentimetresOffMissesAndTheFailureIsRecorded) {
  RunOptions options;
  options.belief_shifts.push_back({2, "a", Eigen::Vector3d(0.0, 0.03, 0.0)});
  const RunResult r = RunScenario(PickAndPlace(), ProjectCatalog(), options);
  ASSERT_EQ(r.failures.size(), 2u);
  EXPECT_EQ(r.failures[0].kind, "GraspFailure");
  EXPECT_EQ(r.failures[0].step, 2);
  EXPECT_THAT(r.failures[0].detail, HasSubstr("closed on nothing"));
  // Eq. 1's context: the KB's state before the action.
  EXPECT_THAT(r.failures[0].context, ::testing::Contains("clear(a)"));
  EXPECT_EQ(r.failures[1].kind, "PlaceFailure");
  EXPECT_THAT(r.failures[1].detail, HasSubstr("the gripper is empty"));
  EXPECT_FALSE(r.ok);  // failures the scene did not expect
  // a never moved; the truth and, once it looked again, the KB say so.
  const FrameRecord& last = r.frames.back();
  EXPECT_NEAR(TruthOf(last, "a").xyz_m.y(), 0.0, 0.002);
  EXPECT_THAT(last.truth, ::testing::Contains("handempty"));
  EXPECT_THAT(last.believed, ::testing::Contains("handempty"));

  // A scene that expects the failures passes.
  const RunResult expected = RunScenario(
      PickAndPlace("  - {after: 2, failed: [GraspFailure]}\n  - {after: 3, failed: [PlaceFailure]}\n"),
      ProjectCatalog(), options);
  EXPECT_TRUE(expected.ok);
  for (const FailureRecord& f : expected.failures) EXPECT_TRUE(f.expected) << f.kind;
  // ... and one that expects a failure that does not happen fails.
  const RunResult unmet = RunScenario(PickAndPlace("  - {after: 3, failed: [StackFailure]}\n"),
                                      ProjectCatalog(), {});
  EXPECT_FALSE(unmet.ok);
  ASSERT_FALSE(unmet.expects.empty());
  EXPECT_THAT(unmet.expects.back().not_failed, ::testing::ElementsAre("StackFailure"));
}

TEST(ActingOnBeliefTest, NothingBelievedToPointAtIsAFailedActionNotAnError) {
  // No look before the pick: the KB believes in nothing yet.
  const sim::SceneDescription scene = sim::ParseScene(R"yaml(name: blind
support: table
objects:
  - {id: a, type: red_block, xyz: [1.15, 0.0, 0.72]}
steps:
  - {pick: a, observe: 2}
  - {put_down: a, observe: 2}
)yaml",
                                                      "blind.yaml", ProjectCatalog());
  const RunResult r = RunScenario(scene, ProjectCatalog());
  ASSERT_EQ(r.failures.size(), 2u);
  EXPECT_EQ(r.failures[0].kind, "GraspFailure");
  EXPECT_THAT(r.failures[0].detail, HasSubstr("believes in no object 'a'"));
  EXPECT_EQ(r.failures[1].kind, "PlaceFailure");
}

}  // namespace
}  // namespace scenecheck::harness
