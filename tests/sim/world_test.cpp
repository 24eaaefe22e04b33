#include "scenecheck/sim/world.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scenecheck/sim/scene.h"
#include "test_catalog.h"

namespace scenecheck::sim {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::ProjectCatalog;
using testing::TableScene;


constexpr char kTower[] = R"(  - {id: c, type: blue_block, xyz: [1.2, 0.0, 0.72], yaw_deg: 10}
  - {id: b, type: green_block, on: c}
  - {id: a, type: red_block, on: b}
  - {id: f, type: yellow_block, xyz: [1.1, 0.25, 0.72]}
)";

TEST(WorldTest, SettledBlockRestsOnTheTableTop) {
  World world(TableScene("  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72], yaw_deg: 30}\n"),
              ProjectCatalog());
  ASSERT_TRUE(world.Settle());
  const ObjectState a = world.Object("a");
  // Bottom face on the table top (0.72 m) within 1 mm; still upright; yaw kept.
  EXPECT_NEAR(a.X_WO.translation().z(), 0.72, 0.001);
  EXPECT_NEAR(a.X_WO.translation().x(), 1.2, 0.001);
  EXPECT_GT(a.X_WO.linear().col(2).z(), std::cos(1.0 * M_PI / 180.0));
  EXPECT_NEAR(std::atan2(a.X_WO.linear()(1, 0), a.X_WO.linear()(0, 0)), 30.0 * M_PI / 180.0, 0.01);
  EXPECT_NEAR(a.size_m.x(), 0.06, 1e-4);
}

TEST(WorldTest, OracleReportsTowerFactsFromContacts) {
  World world(TableScene(kTower), ProjectCatalog());
  ASSERT_TRUE(world.Settle());
  const auto facts = world.TrueFacts();
  EXPECT_THAT(facts, Contains("on(a,b)"));
  EXPECT_THAT(facts, Contains("on(b,c)"));
  EXPECT_THAT(facts, Contains("on_table(c)"));
  EXPECT_THAT(facts, Contains("on_table(f)"));
  EXPECT_THAT(facts, Contains("clear(a)"));
  EXPECT_THAT(facts, Contains("clear(f)"));
  EXPECT_THAT(facts, Contains("handempty"));
  EXPECT_THAT(facts, Not(Contains("clear(b)")));
  EXPECT_THAT(facts, Not(Contains("clear(c)")));
  EXPECT_THAT(facts, Not(Contains("on_table(a)")));
  EXPECT_THAT(facts, Not(Contains("on_table(b)")));
  EXPECT_THAT(facts, Not(Contains("on(a,c)")));
  // Stacked heights: 0.72 + k * 0.06 within 1 mm.
  EXPECT_NEAR(world.Object("b").X_WO.translation().z(), 0.78, 0.001);
  EXPECT_NEAR(world.Object("a").X_WO.translation().z(), 0.84, 0.001);
}

TEST(WorldTest, GroundSupportGivesOnGround) {
  const SceneDescription scene = ParseScene(R"(name: g
support: ground
objects:
  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.0]}
  - {id: b, type: green_block, on: a}
)",
                                            "inline.yaml", ProjectCatalog());
  World world(scene, ProjectCatalog());
  ASSERT_TRUE(world.Settle());
  EXPECT_THAT(world.TrueFacts(), Contains("on_ground(a)"));
  EXPECT_THAT(world.TrueFacts(), Contains("on(b,a)"));
  EXPECT_THAT(world.TrueFacts(), Not(Contains("on_ground(b)")));
}

TEST(WorldTest, PickingAnObjectUnderAnotherIsRefused) {
  World world(TableScene(kTower), ProjectCatalog());
  world.Settle();
  try {
    world.Pick("b");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot pick 'b': 'a' is on it"));
  }
  EXPECT_THROW(world.StackHeld("c", {0, 0}), std::runtime_error);  // empty hand
}

TEST(WorldTest, PickAndStackMovesTheObjectAndTheFacts) {
  World world(TableScene(kTower), ProjectCatalog());
  world.Settle();
  world.Pick("f");
  EXPECT_EQ(world.held(), "f");
  EXPECT_THAT(world.TrueFacts(), Contains("holding(f)"));
  EXPECT_THAT(world.TrueFacts(), Not(Contains("handempty")));
  // Held objects follow the gripper.
  EXPECT_LT((world.Object("f").p_W_center - world.gripper_p_W()).norm(), 1e-6);
  world.StackHeld("a", {0.0, 0.0});
  ASSERT_TRUE(world.Settle());
  EXPECT_THAT(world.TrueFacts(), Contains("on(f,a)"));
  EXPECT_THAT(world.TrueFacts(), Not(Contains("clear(a)")));
  EXPECT_NEAR(world.Object("f").X_WO.translation().z(), 0.90, 0.0015);
}

TEST(WorldTest, StackFarOffCentreFalls) {
  World world(TableScene(kTower), ProjectCatalog());
  world.Settle();
  world.Pick("f");
  // 4.5 cm off a 6 cm block: the centre of mass is 1.5 cm beyond the support edge.
  world.StackHeld("a", {0.045, 0.0});
  world.Advance(2.0);
  EXPECT_THAT(world.TrueFacts(), Not(Contains("on(f,a)")));
  EXPECT_LT(world.Object("f").X_WO.translation().z(), 0.85);
}

TEST(WorldTest, GraspAtClosesOnWhatIsThereAndKeepsTheGraspOffset) {
  World world(TableScene(kTower), ProjectCatalog());
  world.Settle();
  const Eigen::Vector3d centre = world.Object("f").p_W_center;
  // 1 cm off the centre of a 6 cm block: inside its footprint by 2 cm, so it is grasped.
  const GraspOutcome g = world.GraspAt(centre + Eigen::Vector3d(0.01, 0.0, 0.0), 0.0);
  ASSERT_EQ(g.grasped, "f") << g.reason;
  EXPECT_EQ(world.held(), "f");
  EXPECT_NEAR((world.grasp_p_W() - centre).x(), 0.01, 1e-9);
  // Carried with that offset: the object's centre is 1 cm from the gripper's point.
  EXPECT_NEAR((world.Object("f").p_W_center - world.gripper_p_W()).norm(), 0.01, 1e-6);
  // Released with the gripper over a free spot at the believed height: the object lands
  // 1 cm off the gripper's point, where the physics then keeps it.
  const Eigen::Vector3d q(1.0, -0.2, 0.72 + 0.03);
  const Eigen::Vector3d opened = world.ReleaseHeldAt(q, 0.0);
  EXPECT_NEAR(opened.z(), q.z(), 0.001);
  ASSERT_TRUE(world.Settle());
  EXPECT_NEAR(world.Object("f").p_W_center.x(), q.x() - 0.01, 0.002);
  EXPECT_NEAR(world.Object("f").p_W_center.y(), q.y(), 0.002);
  EXPECT_THAT(world.TrueFacts(), Contains("on_table(f)"));
}

TEST(WorldTest, GraspAtMissesBesideAnObjectAndUnderAnother) {
  World world(TableScene(kTower), ProjectCatalog());
  world.Settle();
  // 3 cm off a 6 cm block's centre: the finger lands on its edge.
  const GraspOutcome miss =
      world.GraspAt(world.Object("f").p_W_center + Eigen::Vector3d(0.03, 0.0, 0.0), 0.0);
  EXPECT_FALSE(miss.grasped);
  EXPECT_THAT(miss.reason, HasSubstr("closed on nothing"));
  // The middle of a tower: the fingers meet the block on top.
  const GraspOutcome blocked = world.GraspAt(world.Object("b").p_W_center, 0.0);
  EXPECT_FALSE(blocked.grasped);
  EXPECT_THAT(blocked.reason, HasSubstr("'a', which is on 'b'"));
  EXPECT_FALSE(world.held());
}

TEST(WorldTest, ReleaseComesDownGuardedOntoWhatIsBelow) {
  World world(TableScene(kTower), ProjectCatalog());
  world.Settle();
  world.Pick("f");
  // The gripper is sent 4 cm too low over the tower (a belief of the tower 4 cm short):
  // the descent stops on a's top instead of pushing f into it.
  const Eigen::Vector3d a_top = world.Object("a").p_W_center + Eigen::Vector3d(0, 0, 0.03);
  const Eigen::Vector3d opened = world.ReleaseHeldAt(a_top + Eigen::Vector3d(0, 0, 0.03 - 0.04), 0.0);
  EXPECT_NEAR(opened.z(), a_top.z() + 0.03, 0.001);
  ASSERT_TRUE(world.Settle());
  EXPECT_THAT(world.TrueFacts(), Contains("on(f,a)"));
}

TEST(WorldTest, AnObjectsWorldExtentIsItsShapesNotItsBoxs) {
  World world(TableScene("  - {id: p, type: pink_ball, xyz: [1.2, 0.0, 0.72], yaw_deg: 45}\n"
                    "  - {id: a, type: red_block, xyz: [1.0, 0.2, 0.72], yaw_deg: 45}\n"),
              ProjectCatalog());
  const ObjectState ball = world.Object("p");
  ASSERT_TRUE(ball.extent_W.has_value());
  // A ball's box turned 45 degrees spans sqrt(2) of its diameter; the ball does not.
  EXPECT_NEAR(ball.extent_W->x(), ball.size_m.x(), 0.003);
  EXPECT_NEAR(ball.extent_W->y(), ball.size_m.y(), 0.003);
  const ObjectState block = world.Object("a");
  EXPECT_NEAR(block.extent_W->x(), 0.06 * std::sqrt(2.0), 0.001);  // a block is its box
}

TEST(WorldTest, RemovingTheBaseBringsTheTowerDown) {
  World world(TableScene(kTower), ProjectCatalog());
  world.Settle();
  world.Remove("c");
  EXPECT_FALSE(world.Has("c"));
  world.Settle();
  const auto facts = world.TrueFacts();
  EXPECT_THAT(facts, Contains("on_table(b)"));
  EXPECT_NEAR(world.Object("b").X_WO.translation().z(), 0.72, 0.002);
  // The 6 cm drop may or may not topple a; the oracle must agree with where it is.
  const double a_bottom = world.Object("a").X_WO.translation().z();
  if (std::abs(a_bottom - 0.78) < 0.002) {
    EXPECT_THAT(facts, Contains("on(a,b)"));
  } else {
    EXPECT_THAT(facts, Contains("on_table(a)"));
    EXPECT_THAT(facts, Contains("clear(b)"));
  }
}

TEST(WorldTest, SameSceneGivesBitIdenticalPoses) {
  World w1(TableScene(kTower), ProjectCatalog());
  World w2(TableScene(kTower), ProjectCatalog());
  w1.Advance(1.5);
  w2.Advance(1.5);
  const auto o1 = w1.Objects();
  const auto o2 = w2.Objects();
  ASSERT_EQ(o1.size(), o2.size());
  for (std::size_t i = 0; i < o1.size(); ++i) {
    EXPECT_TRUE(o1[i].X_WO.matrix() == o2[i].X_WO.matrix()) << o1[i].id;
  }
}

TEST(WorldTest, CameraLooksAlongBaseXPitchedDown) {
  SceneDescription scene = TableScene("  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}\n");
  World world(scene, ProjectCatalog());
  const Eigen::Isometry3d X_WC = world.X_WC();
  EXPECT_NEAR(X_WC.translation().z(), 1.05, 1e-12);
  const Eigen::Vector3d z_C = X_WC.linear().col(2);  // optical axis
  EXPECT_NEAR(z_C.x(), std::cos(20.0 * M_PI / 180.0), 1e-9);
  EXPECT_NEAR(z_C.z(), -std::sin(20.0 * M_PI / 180.0), 1e-9);
  EXPECT_NEAR(X_WC.linear().col(0).y(), -1.0, 1e-9);  // image x is the robot's right
  world.SetBase({0.0, 0.0}, M_PI / 2);
  EXPECT_NEAR(world.X_WC().linear().col(2).y(), std::cos(20.0 * M_PI / 180.0), 1e-9);
}

}  // namespace
}  // namespace scenecheck::sim

namespace scenecheck::sim {
namespace {

SceneDescription PairWithOffset(double offset_x_m) {
  return ParseScene(R"(name: p
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: b, type: blue_block, xyz: [1.2, 0.0, 0.72]}
  - {id: a, type: red_block, on: b, offset: [)" +
                        std::to_string(offset_x_m) + R"(, 0.0]}
)",
                    "inline.yaml", testing::ProjectCatalog());
}

TEST(StabilityTest, CentredTopIsStableBothWays) {
  World world(PairWithOffset(0.0), testing::ProjectCatalog());
  world.Settle();
  const StabilityTruth s = world.Stability("a", "b");
  EXPECT_TRUE(s.stable);
  EXPECT_TRUE(s.analytic_stable);
  // Centre of a 6 cm cube over a 6 cm support: 3 cm from every edge.
  EXPECT_NEAR(s.com_margin_m, 0.03, 0.001);
  EXPECT_LT(s.moved_m, 0.001);
}

TEST(StabilityTest, TopPastItsTippingPointIsUnstableBothWays) {
  World world(PairWithOffset(0.04), testing::ProjectCatalog());
  // Judged at once, before the world itself lets it fall.
  const StabilityTruth s = world.Stability("a", "b");
  EXPECT_FALSE(s.stable);
  EXPECT_FALSE(s.analytic_stable);
  EXPECT_NEAR(s.com_margin_m, -0.01, 0.001);
  EXPECT_GT(s.moved_m, 0.01);
  // The world judged is not changed by the judging.
  EXPECT_NEAR(world.Object("a").X_WO.translation().x(), 1.24, 1e-4);
}

TEST(StabilityTest, OffsetShortOfTheEdgeStaysStable) {
  World world(PairWithOffset(0.02), testing::ProjectCatalog());
  world.Settle();
  const StabilityTruth s = world.Stability("a", "b");
  EXPECT_TRUE(s.stable);
  EXPECT_TRUE(s.agree());
  EXPECT_NEAR(s.com_margin_m, 0.01, 0.001);
}

TEST(StabilityTest, AllPairsFromOneSimulationGiveEachPairsOwnVerdict) {
  // A stable tower of two on c, and a block past its tipping point on d.
  const SceneDescription scene = ParseScene(R"(name: two_stacks
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: c, type: green_block, xyz: [1.2, -0.2, 0.72]}
  - {id: b, type: blue_block, on: c}
  - {id: a, type: red_block, on: b, offset: [0.01, 0.0]}
  - {id: d, type: yellow_block, xyz: [1.2, 0.2, 0.72]}
  - {id: e, type: red_block, on: d, offset: [0.04, 0.0]}
)",
                                            "inline.yaml", testing::ProjectCatalog());
  World world(scene, testing::ProjectCatalog());
  const std::vector<std::pair<std::string, std::string>> on = {
      {"a", "b"}, {"b", "c"}, {"e", "d"}};
  const std::vector<StabilityTruth> all = world.Stabilities(on);
  ASSERT_EQ(all.size(), 3u);
  for (std::size_t k = 0; k < on.size(); ++k) {
    const StabilityTruth one = world.Stability(on[k].first, on[k].second);
    EXPECT_EQ(all[k].stable, one.stable) << k;
    EXPECT_EQ(all[k].moved_m, one.moved_m) << k;  // the same simulation, bit for bit
    EXPECT_EQ(all[k].tilt_rad, one.tilt_rad) << k;
    EXPECT_EQ(all[k].com_margin_m, one.com_margin_m) << k;
  }
  EXPECT_TRUE(all[0].stable);
  EXPECT_TRUE(all[1].stable);
  EXPECT_FALSE(all[2].stable);
  EXPECT_TRUE(world.Stabilities({}).empty());
}

}  // namespace
}  // namespace scenecheck::sim
