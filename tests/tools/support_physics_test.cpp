// The KB's on and stable (kb/src/relations.cpp) against Bullet on the same boxes: an
// object on two supports, and a top whose load moves its centre of pressure. Each case
// reads the true poses of a simulated scene, computes the relations on them, and checks
// them against the contact facts and the forward-simulated stability of the oracle.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "project_catalog.h"
#include "scenecheck/kb/relations.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"

namespace scenecheck::harness {
namespace {

sim::SceneDescription Scene(const std::string& objects) {
  return sim::ParseScene("name: t\nsupport: table\ntable: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}\n"
                         "objects:\n" + objects,
                         "inline.yaml", ProjectCatalog());
}

// The true boxes as KB objects (ids 1, 2, ... in the world's order) and their names.
std::vector<kb::ObjectBelief> TrueBoxes(const sim::World& world, std::vector<std::string>* names) {
  std::vector<kb::ObjectBelief> out;
  for (const sim::ObjectState& s : world.Objects()) {
    kb::ObjectBelief o;
    o.id = static_cast<int>(out.size()) + 1;
    o.box_W.center_W = s.p_W_center;
    o.box_W.size_m = s.size_m;
    o.box_W.yaw_rad = std::atan2(s.X_WO.linear()(1, 0), s.X_WO.linear()(0, 0));
    o.confidence = 1.0;
    out.push_back(o);
    names->push_back(s.id);
  }
  return out;
}

std::vector<std::string> KbFacts(const sim::World& world) {
  std::vector<std::string> names;
  const std::vector<kb::ObjectBelief> objects = TrueBoxes(world, &names);
  const kb::Relations r = kb::ComputeRelations(objects, {}, kb::RelationParams{});
  std::vector<std::string> facts;
  for (const kb::OnRelation& on : r.on) {
    const std::string pair = names[on.top - 1] + "," + names[on.bottom - 1];
    facts.push_back("on(" + pair + ")");
    if (on.stable) facts.push_back("stable(" + pair + ")");
  }
  std::sort(facts.begin(), facts.end());
  return facts;
}

bool Has(const std::vector<std::string>& facts, const std::string& f) {
  return std::find(facts.begin(), facts.end(), f) != facts.end();
}

TEST(SupportPhysics, ABoardAcrossTwoBlocksIsOnBothAndStable) {
  // A 16 x 6 x 2 cm board across two blocks 4 cm apart (centres 10 cm).
  sim::World world(Scene("  - {id: a, type: red_block, xyz: [1.20, 0.0, 0.72]}\n"
                         "  - {id: b, type: blue_block, xyz: [1.30, 0.0, 0.72]}\n"
                         "  - {id: c, type: unknown_box, size: [0.16, 0.06, 0.02], colour: [200, 200, 200],"
                         " xyz: [1.25, 0.0, 0.78]}\n"),
                   ProjectCatalog());
  ASSERT_TRUE(world.Settle());
  const std::vector<std::string> truth = world.TrueFacts();
  ASSERT_TRUE(Has(truth, "on(c,a)") && Has(truth, "on(c,b)"));
  EXPECT_TRUE(world.Stability("c", "a").stable);
  const std::vector<std::string> kb = KbFacts(world);
  EXPECT_EQ(kb, std::vector<std::string>({"on(c,a)", "on(c,b)", "stable(c,a)", "stable(c,b)"}));
}

TEST(SupportPhysics, ALoadOnTopDecidesWhetherTheMiddleBlockHolds) {
  // B 2.8 cm off A: alone it holds by 2 mm (eq. 8: 1/15, below the threshold); C on it
  // 1.8 cm back towards A brings the pair's centre 1.1 cm inside A's edge.
  const std::string ab = "  - {id: a, type: red_block, xyz: [1.30, 0.0, 0.72]}\n"
                         "  - {id: b, type: green_block, xyz: [1.328, 0.0, 0.78]}\n";
  {
    sim::World world(Scene(ab + "  - {id: c, type: blue_block, xyz: [1.310, 0.0, 0.84]}\n"),
                     ProjectCatalog());
    EXPECT_TRUE(world.Stability("b", "a").stable);
    EXPECT_TRUE(Has(KbFacts(world), "stable(b,a)"));
  }
  // B 2 cm off A holds alone; with C 2.5 cm further out the pair's centre is 2.5 mm past
  // A's edge: the physics topples it, and the KB calls it unstable.
  const std::string ab2 = "  - {id: a, type: red_block, xyz: [1.30, 0.0, 0.72]}\n"
                          "  - {id: b, type: green_block, xyz: [1.32, 0.0, 0.78]}\n";
  {
    sim::World world(Scene(ab2), ProjectCatalog());
    EXPECT_TRUE(world.Stability("b", "a").stable);
    EXPECT_TRUE(Has(KbFacts(world), "stable(b,a)"));
  }
  {
    sim::World world(Scene(ab2 + "  - {id: c, type: blue_block, xyz: [1.345, 0.0, 0.84]}\n"),
                     ProjectCatalog());
    EXPECT_FALSE(world.Stability("b", "a").stable);
    const std::vector<std::string> kb = KbFacts(world);
    EXPECT_TRUE(Has(kb, "on(b,a)"));
    EXPECT_FALSE(Has(kb, "stable(b,a)"));
  }
}

}  // namespace
}  // namespace scenecheck::harness
