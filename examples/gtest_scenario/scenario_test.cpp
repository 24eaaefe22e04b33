// Scenario tests of a robot's scene interpretation, written against the installed
// scenecheck package: a scene from a file and one built in code, run through the paper's
// stack, and what it believed checked frame by frame.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <tuple>

#include "scenecheck/harness/session.h"
#include "scenecheck/testing/matchers.h"

namespace {

using scenecheck::harness::RunResult;
using scenecheck::harness::Session;
using scenecheck::testing::AgreesWithTruthFrom;
using scenecheck::testing::Believes;
using scenecheck::testing::HoldsThroughout;
using ::testing::Not;

// The paper's Fig. 1 plan, whose last stack falls (scenes/stack_failure.yaml).
TEST(ScenarioTest, TheKbFollowsAStackThatFalls) {
  Session session(std::string(SCENES_DIR) + "/stack_failure.yaml");
  const RunResult& trace = session.Finish();

  EXPECT_THAT(trace, Believes("on_table(b)").AfterStep(1));
  EXPECT_THAT(trace, Believes("on(b,c)").AfterStep(3));
  EXPECT_THAT(trace, Believes("holding(a)").AfterStep(4));
  EXPECT_THAT(trace, HoldsThroughout("on_table(c)"));
  EXPECT_THAT(trace, HoldsThroughout("on(b,c)").FromStep(3));
  // a fell beside the tower: the KB does not keep it on b, and agrees with the truth
  // again by the end.
  EXPECT_THAT(trace, Not(Believes("on(a,b)")));
  EXPECT_THAT(trace, AgreesWithTruthFrom(trace.frames.back().frame - 5));
  ASSERT_EQ(trace.failures.size(), 1u);
  EXPECT_EQ(trace.failures[0].kind, "StackFailure");
}

// A scene built in code, run step by step.
TEST(ScenarioTest, AStackBuiltInCodeIsBelievedAsItIsBuilt) {
  scenecheck::sim::SceneDescription scene;
  scene.name = "two_blocks";
  scene.path = "two_blocks (in code)";
  scene.seed = 3;
  scene.table = scenecheck::sim::TableDesc{};
  const double top = scene.table->top_z();
  for (const auto& [id, type, y] : {std::tuple{"red", "red_block", -0.1},
                                    std::tuple{"blue", "blue_block", 0.1}}) {
    scenecheck::sim::ObjectDesc o;
    o.id = id;
    o.type = type;
    o.xyz_m = Eigen::Vector3d(1.15, y, top);
    scene.objects.push_back(o);
  }
  using Kind = scenecheck::sim::Step::Kind;
  scenecheck::sim::Step look;
  look.kind = Kind::kObserve;
  look.frames = 8;
  scenecheck::sim::Step pick;
  pick.kind = Kind::kPick;
  pick.object = "red";
  pick.frames = 4;
  scenecheck::sim::Step stack;
  stack.kind = Kind::kStack;
  stack.object = "red";
  stack.onto = "blue";
  stack.frames = 8;
  scene.steps = {look, pick, stack};

  Session session(scene);
  ASSERT_EQ(session.steps(), 3);
  ASSERT_TRUE(session.Step());
  EXPECT_THAT(session.frames(), Believes("on_table(red)"));
  EXPECT_THAT(session.frames(), Not(Believes("near(blue,red)")));  // 20 cm apart
  ASSERT_TRUE(session.Step());
  EXPECT_THAT(session.frames(), Believes("holding(red)"));
  ASSERT_TRUE(session.Step());
  EXPECT_FALSE(session.Step());
  const RunResult& trace = session.Finish();
  EXPECT_THAT(trace, Believes("on(red,blue)"));
  EXPECT_THAT(trace, HoldsThroughout("on_table(blue)"));
  EXPECT_THAT(trace, AgreesWithTruthFrom(trace.frames.back().frame - 2));
}

}  // namespace
