// Scoring every believed object: ghosts, duplicates, missing objects, wrong types and
// colours, and identity switches over time, on hand-made frames whose answer is known.

#include "scenecheck/harness/scoring.h"
#include "frame_record.h"
#include "project_catalog.h"

#include <gtest/gtest.h>

#include <string>

namespace scenecheck::harness {
namespace {

TruthRecord True(const std::string& id, const std::string& type, Eigen::Vector3d xyz) {
  TruthRecord t;
  t.id = id;
  t.type = type;
  t.xyz_m = xyz;
  t.size_m = Eigen::Vector3d(0.06, 0.06, 0.06);
  return t;
}

ObjectRecord Believed(const std::string& id, int kb_id, Eigen::Vector3d xyz,
                      std::optional<std::string> type, std::optional<std::string> colour) {
  ObjectRecord o;
  o.id = id;
  o.kb_id = kb_id;
  o.xyz_m = xyz;
  o.size_m = Eigen::Vector3d(0.06, 0.06, 0.06);
  o.type = std::move(type);
  o.colour = std::move(colour);
  return o;
}

TEST(ScoringTest, EveryBelievedObjectCounts) {
  const auto types = TypeTruths(ProjectCatalog());
  const std::string red = types.at("red_block").colour;
  ASSERT_FALSE(red.empty());
  ASSERT_FALSE(types.at("unknown_box").modelled);
  FrameRecord f;
  f.truth_objects = {True("a", "red_block", {1.0, 0.0, 0.75}),
                     True("u", "unknown_box", {1.3, 0.0, 0.75}),
                     True("c", "blue_block", {1.0, 0.3, 0.75})};
  f.objects = {Believed("a", 1, {1.0, 0.0, 0.75}, "red_block", red),
               Believed("u", 2, {1.3, 0.0, 0.75}, "yellow_block", "yellow"),  // wrong type
               Believed("kb3", 3, {1.02, 0.01, 0.75}, std::nullopt, std::nullopt),  // in a
               Believed("kb4", 4, {0.5, -0.3, 0.75}, std::nullopt, std::nullopt)};  // nowhere
  const ObjectTally t = ScoreObjects(f, types);
  EXPECT_EQ(t.truth, 3);
  EXPECT_EQ(t.matched, 2);
  EXPECT_EQ(t.missing, 1);  // c
  EXPECT_EQ(t.duplicates, 1);
  EXPECT_EQ(t.ghosts, 1);
  EXPECT_EQ(t.type_right, 1);  // u should be untyped
  EXPECT_EQ(t.colour_right, 1);
  EXPECT_FALSE(t.exact());
  EXPECT_FALSE(BeliefEqualsTruth(f, types));

  FrameRecord clean;
  clean.truth_objects = {True("a", "red_block", {1.0, 0.0, 0.75}),
                         True("u", "unknown_box", {1.3, 0.0, 0.75})};
  clean.objects = {Believed("a", 1, {1.0, 0.0, 0.75}, "red_block", red),
                   Believed("u", 2, {1.3, 0.0, 0.75}, std::nullopt, std::nullopt)};
  EXPECT_TRUE(ScoreObjects(clean, types).exact());
  EXPECT_TRUE(BeliefEqualsTruth(clean, types));
  clean.unexpected = {"near(a,u)"};  // a false fact is enough to differ
  EXPECT_FALSE(BeliefEqualsTruth(clean, types));
}

TEST(ScoringTest, IdentitySwitchesCountChangesOfTheKbObjectStandingForATrueOne) {
  FrameRecord f0, f1, f2, f3;
  for (FrameRecord* f : {&f0, &f1, &f2, &f3}) f->truth_objects = {True("a", "red_block", {1, 0, 0.75})};
  f0.objects = {Believed("a", 1, {1, 0, 0.75}, "red_block", std::nullopt)};
  f1.objects = {Believed("a", 1, {1, 0, 0.75}, "red_block", std::nullopt)};
  f2.objects = {Believed("a", 5, {1, 0, 0.75}, "red_block", std::nullopt)};  // a new KB object
  f3.objects = {};  // unseen: no switch by itself
  const std::vector<FrameRecord> frames{f0, f1, f2, f3, f2};
  EXPECT_EQ(IdentitySwitches(frames), 1);
  EXPECT_EQ(IdentitySwitches(frames, 2), 0);  // from frame 2 on, kb5 throughout
}

TEST(NamingTest, TheHeldBeliefIsNamedAfterTheHeldObjectWhereverItsBoxIs) {
  // In the frame after a pick the KB's box of the held object may lag the gripper: it is
  // still the object the robot holds.
  std::vector<kb::ObjectBelief> believed(2);
  believed[0].id = 1;  // the held object's box, left 25 cm behind where the gripper is
  believed[0].held = true;
  believed[0].box_W.center_W = Eigen::Vector3d(1.0, 0.0, 0.75);
  believed[1].id = 2;
  believed[1].box_W.center_W = Eigen::Vector3d(1.3, 0.2, 0.75);
  std::vector<sim::ObjectState> truth(2);
  truth[0].id = "a";
  truth[0].held = true;
  truth[0].size_m = Eigen::Vector3d(0.06, 0.06, 0.06);
  truth[0].p_W_center = Eigen::Vector3d(1.0, 0.0, 1.0);
  truth[1].id = "b";
  truth[1].size_m = Eigen::Vector3d(0.06, 0.06, 0.06);
  truth[1].p_W_center = Eigen::Vector3d(1.3, 0.2, 0.75);
  const Naming naming(believed, truth);
  EXPECT_EQ(naming(1), "a");
  EXPECT_EQ(naming(2), "b");

  // A belief that is not held, where the held object was, is not named after it.
  believed[0].held = false;
  believed.push_back(believed[0]);
  believed.back().id = 3;
  believed.back().held = true;
  believed.back().box_W.center_W = Eigen::Vector3d(1.0, 0.0, 1.2);
  const Naming again(believed, truth);
  EXPECT_EQ(again(3), "a");
  EXPECT_EQ(again(1), "kb1");
}

}  // namespace
}  // namespace scenecheck::harness
