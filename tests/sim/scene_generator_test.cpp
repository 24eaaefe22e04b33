// Generated scenes: seeded, and each kind gives the relations it promises once the
// physics has settled (checked with the oracle, not with the generator's own geometry).

#include "scenecheck/sim/scene_generator.h"
#include "scenecheck/sim/scene_grammar.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "scenecheck/sim/ground_truth.h"
#include "scenecheck/sim/world.h"
#include "test_catalog.h"

namespace scenecheck::sim {
namespace {

using ::testing::HasSubstr;
using Kind = SceneGeneratorParams::Kind;

int CountPrefix(const std::vector<std::string>& facts, const std::string& prefix) {
  return static_cast<int>(std::count_if(
      facts.begin(), facts.end(), [&](const std::string& f) { return f.rfind(prefix, 0) == 0; }));
}

struct Settled {
  std::vector<std::string> facts;
  std::vector<std::string> near;
  SceneDescription scene;
};

Settled GenerateAndSettle(const SceneGeneratorParams& p, std::uint64_t seed) {
  Settled s;
  s.scene = GenerateScene(p, testing::ProjectCatalog(), seed, "gen");
  World world(s.scene, testing::ProjectCatalog());
  world.Settle();
  s.facts = world.TrueFacts();
  s.near = TrueNearFacts(world.Objects(), s.facts);
  return s;
}

// What the generators draw is a scene a user could have written: it passes the checks
// at load (no shared volume, limits, names), for the paper's mix and the grammar alike.
TEST(SceneGeneratorTest, EveryDrawnScenePassesTheChecksAtLoad) {
  SceneGeneratorParams paper;
  SceneGrammarParams grammar;
  int grammar_scenes = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    EXPECT_NO_THROW(ValidateScene(GenerateScene(paper, testing::ProjectCatalog(), seed, "paper"),
                                  testing::ProjectCatalog()))
        << "seed " << seed;
    SceneDescription g;
    try {
      g = GenerateGrammarScene(grammar, testing::ProjectCatalog(), seed, "grammar");
    } catch (const std::runtime_error&) {
      continue;  // motifs that could not be placed apart: the callers redraw
    }
    ++grammar_scenes;
    try {
      ValidateScene(g, testing::ProjectCatalog());
    } catch (const std::runtime_error& e) {
      ADD_FAILURE() << "grammar seed " << seed << ": " << e.what() << "\n" << SceneToYaml(g);
    }
  }
  EXPECT_GT(grammar_scenes, 250);
}

TEST(SceneGeneratorTest, SpecsFoundByFuzzingAreRefusedInOneLine) {
  for (const std::string& spec : {std::string("rand\nom"), std::string("random:towers=2147483647"),
                                  std::string("random:near=2147483647"),
                                  std::string("random:objects=5,towers=9")}) {
    try {
      ParseGeneratorSpec(spec);
      ADD_FAILURE() << spec;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

TEST(SceneGeneratorTest, SameSeedSameSceneOtherSeedOtherScene) {
  const SceneGeneratorParams p;
  const SceneDescription a = GenerateScene(p, testing::ProjectCatalog(), 5, "a");
  const SceneDescription b = GenerateScene(p, testing::ProjectCatalog(), 5, "a");
  const SceneDescription c = GenerateScene(p, testing::ProjectCatalog(), 6, "a");
  ASSERT_EQ(a.objects.size(), 10u);
  ASSERT_EQ(b.objects.size(), a.objects.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].id, b.objects[i].id);
    EXPECT_EQ(a.objects[i].type, b.objects[i].type);
    EXPECT_EQ(a.objects[i].on, b.objects[i].on);
    EXPECT_EQ(a.objects[i].xyz_m.has_value(), b.objects[i].xyz_m.has_value());
    if (a.objects[i].xyz_m) {
      EXPECT_EQ(*a.objects[i].xyz_m, *b.objects[i].xyz_m);
    }
    EXPECT_EQ(a.objects[i].yaw_rad, b.objects[i].yaw_rad);
    if (i < c.objects.size() &&
        (a.objects[i].type != c.objects[i].type || a.objects[i].yaw_rad != c.objects[i].yaw_rad)) {
      differs = true;
    }
  }
  EXPECT_TRUE(differs);
  EXPECT_EQ(a.seed, 5u);
}

TEST(SceneGeneratorTest, TowersGiveOnRelations) {
  SceneGeneratorParams p;
  p.kind = Kind::kTowers;
  p.objects = 7;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Settled s = GenerateAndSettle(p, seed);
    int expected_on = 0;
    for (const auto& o : s.scene.objects) expected_on += o.on ? 1 : 0;
    EXPECT_GE(expected_on, p.Towers()) << seed;  // each tower has >= 2 blocks
    EXPECT_EQ(CountPrefix(s.facts, "on("), expected_on) << seed;
    for (const auto& o : s.scene.objects) {
      const std::string fact = o.on ? "on(" + o.id + "," + *o.on + ")" : "on_table(" + o.id + ")";
      EXPECT_THAT(s.facts, ::testing::Contains(fact)) << seed;
    }
  }
}

TEST(SceneGeneratorTest, NearPairsStraddleEq9sBoundAndNothingElseHolds) {
  SceneGeneratorParams p;
  p.kind = Kind::kNearPairs;
  p.objects = 6;
  int near = 0, not_near = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Settled s = GenerateAndSettle(p, seed);
    EXPECT_EQ(CountPrefix(s.facts, "on("), 0) << seed;
    EXPECT_EQ(CountPrefix(s.facts, "on_table("), 6) << seed;
    EXPECT_LE(static_cast<int>(s.near.size()), p.NearPairs()) << seed;
    // The pairs come first (o1-o2, ...); each stands 1-4 cm inside or outside eq. 9's bound, as
    // the settled world has it (objects move a little as they settle).
    World world(s.scene, testing::ProjectCatalog());
    world.Settle();
    const std::vector<ObjectState> objects = world.Objects();
    ASSERT_GE(objects.size(), 2u * p.NearPairs());
    for (std::size_t k = 0; k < 2u * p.NearPairs(); k += 2) {
      const double margin = NearMargin(objects[k], objects[k + 1]);
      EXPECT_GE(std::abs(margin), 0.009) << seed << ' ' << objects[k].id;
      EXPECT_LE(std::abs(margin), 0.041) << seed << ' ' << objects[k].id;
      (margin >= 0.0 ? near : not_near) += 1;
    }
  }
  EXPECT_GT(near, 0);  // both sides of the bound are drawn
  EXPECT_GT(not_near, 0);
}

TEST(SceneGeneratorTest, NearPairsWithoutMarginAreAllNear) {
  SceneGeneratorParams p;
  p.kind = Kind::kNearPairs;
  p.objects = 6;
  p.near_margin_max_m = p.near_margin_min_m = 0.0;  // gaps of 1-4 cm between the boxes
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Settled s = GenerateAndSettle(p, seed);
    EXPECT_EQ(static_cast<int>(s.near.size()), p.NearPairs()) << seed;
  }
}

TEST(SceneGeneratorTest, NearAxisPutsAPairBesideEachOther) {
  SceneGeneratorParams p;
  p.kind = Kind::kNearPairs;
  p.objects = 2;
  p.near_margin_max_m = p.near_margin_min_m = 0.0;
  p.near_gap_min_m = p.near_gap_max_m = 0.0;  // touching
  int along_x = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    for (const int axis : {-1, 1}) {
      p.near_axis = axis;
      const SceneDescription scene = GenerateScene(p, testing::ProjectCatalog(), seed, "pair");
      ASSERT_EQ(scene.objects.size(), 2u);
      ASSERT_TRUE(scene.objects[0].xyz_m && scene.objects[1].xyz_m);
      const Eigen::Vector3d d = *scene.objects[0].xyz_m - *scene.objects[1].xyz_m;
      if (axis == 1) {
        EXPECT_GT(std::abs(d.y()), std::abs(d.x())) << seed;
      } else {
        along_x += std::abs(d.x()) > std::abs(d.y()) ? 1 : 0;
      }
    }
  }
  EXPECT_GT(along_x, 0);  // either axis: some pairs stand one behind the other
  p.near_axis = 2;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(SceneGeneratorTest, FreeScenesHaveNoPairwiseRelation) {
  SceneGeneratorParams p;
  p.kind = Kind::kFree;
  p.objects = 8;
  p.unknown = 2;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Settled s = GenerateAndSettle(p, seed);
    EXPECT_EQ(CountPrefix(s.facts, "on("), 0) << seed;
    EXPECT_TRUE(s.near.empty()) << seed << ": " << s.near.front();
    EXPECT_EQ(CountPrefix(s.facts, "clear("), 8) << seed;
    EXPECT_EQ(std::count_if(s.scene.objects.begin(), s.scene.objects.end(),
                            [](const ObjectDesc& o) { return o.type == "unknown_box"; }),
              2);
  }
}

TEST(SceneGeneratorTest, GroundScenesRestOnTheGround) {
  SceneGeneratorParams p;
  p.support = Support::kGround;
  p.objects = 6;
  const Settled s = GenerateAndSettle(p, 3);
  EXPECT_FALSE(s.scene.table.has_value());
  EXPECT_EQ(CountPrefix(s.facts, "on_table("), 0);
  EXPECT_GE(CountPrefix(s.facts, "on_ground("), 4);
}

TEST(SceneGeneratorTest, SpecParsesKeysAndNamesBadOnes) {
  const SceneGeneratorParams d = ParseGeneratorSpec("random");
  EXPECT_EQ(d.kind, Kind::kMixed);
  EXPECT_EQ(d.objects, 10);
  const SceneGeneratorParams p = ParseGeneratorSpec(
      "random:kind=towers,objects=9,towers=2,near=1,support=ground,camera=ideal");
  EXPECT_EQ(p.kind, Kind::kTowers);
  EXPECT_EQ(p.objects, 9);
  EXPECT_EQ(p.Towers(), 2);
  EXPECT_EQ(p.NearPairs(), 1);
  EXPECT_EQ(p.support, Support::kGround);
  EXPECT_EQ(p.camera, "ideal");
  EXPECT_TRUE(IsGeneratorSpec("random:objects=3"));
  EXPECT_FALSE(IsGeneratorSpec("scenes/random.yaml"));
  EXPECT_TRUE(ParseGeneratorSpec("random").grammar.empty());
  EXPECT_EQ(ParseGeneratorSpec("random:kind=bridge").grammar, "bridge");
  EXPECT_EQ(ParseGeneratorSpec("random:kind=broad").grammar, "broad");
  EXPECT_EQ(ParseGeneratorSpec("random:kind=grammar_free").grammar, "free");
  auto error = [](const std::string& spec) {
    try {
      ParseGeneratorSpec(spec);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("random:colour=red"), HasSubstr("unknown key 'colour'"));
  EXPECT_THAT(error("random:objects=ten"), HasSubstr("'objects' must be an integer, got 'ten'"));
  EXPECT_THAT(error("random:kind=stacks"), HasSubstr("'kind' must be towers, near, free, mixed, or of the scene grammar broad, bridge"));
  EXPECT_THAT(error("random:objects=3,towers=2"), HasSubstr("cannot make 2 towers"));
  EXPECT_THAT(error("random:kind=free,towers=1"), HasSubstr("kind 'free'"));
  EXPECT_THAT(error("random:objects"), HasSubstr("expected key=value"));
  EXPECT_EQ(ParseGeneratorSpec("random:looks=real").looks, "real");
  EXPECT_THAT(error("random:looks=shiny"), HasSubstr("'looks' must be plain or real"));
}

// The grammar's looks come from their own stream: the layout is the same with or without
// them, and each share is what it says.
TEST(SceneGeneratorTest, LooksChangeNoLayoutAndFollowTheirShares) {
  SceneGrammarParams real, plain, all;
  plain.looks = LookParams::Plain();
  all.looks.textured_share = all.looks.room_share = all.looks.print_share = 1.0;
  int printed = 0, unknown_boxes = 0, rooms = 0, textured = 0, glossy = 0, objects = 0, scenes = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    SceneDescription r, p, a;
    try {
      r = GenerateGrammarScene(real, testing::ProjectCatalog(), seed, "g");
      p = GenerateGrammarScene(plain, testing::ProjectCatalog(), seed, "g");
      a = GenerateGrammarScene(all, testing::ProjectCatalog(), seed, "g");
    } catch (const std::runtime_error&) {
      continue;
    }
    ++scenes;
    ASSERT_EQ(r.objects.size(), p.objects.size());
    for (std::size_t i = 0; i < r.objects.size(); ++i) {
      EXPECT_EQ(r.objects[i].xyz_m.has_value(), p.objects[i].xyz_m.has_value());
      if (r.objects[i].xyz_m) {
        EXPECT_EQ(*r.objects[i].xyz_m, *p.objects[i].xyz_m) << "seed " << seed;
      }
      EXPECT_FALSE(p.objects[i].print || p.objects[i].gloss) << "plain has neither";
      if (a.objects[i].type == "unknown_box") {
        EXPECT_TRUE(a.objects[i].print) << "share 1";
      }
      ++objects;
      glossy += r.objects[i].gloss.has_value();
      if (r.objects[i].type == "unknown_box") {
        ++unknown_boxes;
        printed += r.objects[i].print;
      }
    }
    EXPECT_EQ(r.robot.mount_xyz_m, p.robot.mount_xyz_m);
    EXPECT_FALSE(p.room.has_value());
    EXPECT_EQ(p.floor.kind, SurfaceKind::kPlain);
    ASSERT_TRUE(a.room.has_value());
    // The room holds the robot and every object.
    const Eigen::Vector4d& w = a.room->walls_m;
    EXPECT_LT(w[0], a.robot.base_xy_m.x());
    for (const ObjectDesc& o : a.objects) {
      if (o.xyz_m) {
        EXPECT_LT(o.xyz_m->x(), w[1] - 0.5) << "seed " << seed;
      }
    }
    rooms += r.room.has_value();
    textured += r.floor.kind != SurfaceKind::kPlain;
    EXPECT_NO_THROW(ValidateScene(a, testing::ProjectCatalog()));
  }
  // Defaults: 3 in 4 scenes with a room and textures, half the boxes printed, 30 % gloss.
  ASSERT_GT(scenes, 40);
  EXPECT_NEAR(rooms / double(scenes), 0.75, 0.15);
  EXPECT_NEAR(textured / double(scenes), 0.75, 0.15);
  EXPECT_NEAR(printed / double(unknown_boxes), 0.5, 0.15);
  EXPECT_NEAR(glossy / double(objects), 0.3, 0.1);
}

TEST(SceneGeneratorTest, CrowdedSurfaceIsAClearError) {
  SceneGeneratorParams p;
  p.kind = Kind::kFree;
  p.objects = 30;
  p.table.size_m = Eigen::Vector3d(0.5, 0.4, 0.72);
  try {
    GenerateScene(p, testing::ProjectCatalog(), 1, "crowded");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot place 30 objects"));
  }
}

}  // namespace
}  // namespace scenecheck::sim
