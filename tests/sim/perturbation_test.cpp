// Perturbations a scene can inject (push, bump) move the world as the physics says.

#include <cmath>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"
#include "test_catalog.h"

namespace scenecheck::sim {
namespace {

using ::testing::Contains;
using ::testing::Not;
using testing::ProjectCatalog;
using testing::TableScene;


constexpr char kTower[] = R"(  - {id: c, type: blue_block, xyz: [1.2, 0.0, 0.72]}
  - {id: b, type: green_block, on: c}
  - {id: a, type: red_block, on: b}
)";

TEST(PerturbationTest, APushAtTheCentreOfMassGivesTheMomentumItCarries) {
  World world(TableScene("  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}\n"), ProjectCatalog());
  ASSERT_TRUE(world.Settle());
  const Eigen::Vector3d x0 = world.Object("a").p_W_center;
  // J = m dv: twice the impulse on a copy goes twice as far in a short time (10 ms, in
  // which friction takes at most mu g t = 0.06 m/s of the speed).
  World twice(TableScene("  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}\n"), ProjectCatalog());
  ASSERT_TRUE(twice.Settle());
  world.Push("a", Eigen::Vector3d(0.0, 0.05, 0.0));
  twice.Push("a", Eigen::Vector3d(0.0, 0.10, 0.0));
  world.Advance(0.01);
  twice.Advance(0.01);
  const double d1 = world.Object("a").p_W_center.y() - x0.y();
  const double d2 = twice.Object("a").p_W_center.y() - x0.y();
  EXPECT_GT(d1, 0.0005);                 // it moved along the push
  EXPECT_NEAR(d2 / d1, 2.0, 0.15);       // momentum is linear in the impulse
  EXPECT_NEAR(world.Object("a").p_W_center.x(), x0.x(), 1e-4);  // and only along it
}

TEST(PerturbationTest, APushTopplesATowerAndAFeatherDoesNot) {
  for (const double impulse : {0.002, 0.15}) {
    World world(TableScene(kTower), ProjectCatalog());
    ASSERT_TRUE(world.Settle());
    ASSERT_THAT(world.TrueFacts(), Contains("on(a,b)"));
    // Sideways on the middle block, near its top: it is knocked out from under the top one.
    world.Push("b", Eigen::Vector3d(0.0, impulse, 0.0), 0.05);
    world.Advance(2.0);
    world.Settle();
    const auto facts = world.TrueFacts();
    if (impulse < 0.01) {
      EXPECT_THAT(facts, Contains("on(a,b)"));
      EXPECT_THAT(facts, Contains("on(b,c)"));
    } else {
      EXPECT_THAT(facts, Not(Contains("on(b,c)")));
      EXPECT_THAT(facts, Not(Contains("on(a,b)")));
    }
  }
}

TEST(PerturbationTest, AJoltOfTheTableDragsWhatRestsOnItAlongAndTheTableStaysPut) {
  World world(TableScene("  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}\n"), ProjectCatalog());
  ASSERT_TRUE(world.Settle());
  const Eigen::Vector3d p0 = world.Object("a").p_W_center;
  const double v = 1.5, d = 0.05;
  world.Bump(Eigen::Vector3d(v, 0.0, 0.0), d);
  EXPECT_TRUE(world.bumping());
  EXPECT_THROW(world.Bump(Eigen::Vector3d(v, 0.0, 0.0), d), std::runtime_error);
  world.Advance(2.5 * d);
  EXPECT_FALSE(world.bumping());
  world.Settle();
  const Eigen::Vector3d p1 = world.Object("a").p_W_center;
  // Friction accelerates the block at most mu g while the table outruns it, out and
  // back: it ends mu g d^2 along the jolt (a few mm), never as far as the table went.
  EXPECT_GT(p1.x() - p0.x(), 0.002);
  EXPECT_LT(p1.x() - p0.x(), v * d);
  EXPECT_NEAR(p1.y(), p0.y(), 0.002);
  EXPECT_NEAR(p1.z(), p0.z(), 0.001);  // still on the table top, which stands where it stood
  EXPECT_THAT(world.TrueFacts(), Contains("on_table(a)"));
}

TEST(PerturbationTest, NothingToJoltOnTheGroundNorAPushOnAHeldObject) {
  World ground(ParseScene("name: g\nsupport: ground\nobjects:\n"
                          "  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.0]}\n",
                          "g.yaml", ProjectCatalog()),
               ProjectCatalog());
  EXPECT_THROW(ground.Bump(Eigen::Vector3d(1.0, 0.0, 0.0), 0.05), std::runtime_error);
  ground.Pick("a");
  EXPECT_THROW(ground.Push("a", Eigen::Vector3d(0.1, 0.0, 0.0)), std::runtime_error);
}

}  // namespace
}  // namespace scenecheck::sim
