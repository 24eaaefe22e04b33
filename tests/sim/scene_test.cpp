#include "scenecheck/sim/scene.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_catalog.h"

namespace scenecheck::sim {
namespace {

using ::testing::HasSubstr;
using testing::ProjectCatalog;

constexpr char kGood[] = R"yaml(name: demo
seed: 7
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.05], pitch_deg: 20}
  base: {xy: [0.5, -0.1], yaw_deg: 90}
objects:
  - {id: c, type: green_block, xyz: [1.2, 0.05, 0.72], yaw_deg: 10}
  - {id: b, type: blue_block, on: c}
  - {id: a, type: red_block, xyz: [1.25, -0.2, 0.72]}
  - {id: u, type: unknown_box, size: [0.08, 0.05, 0.12], colour: [200, 180, 40], xyz: [1.0, 0.2, 0.72]}
steps:
  - observe: 10
  - {pick: a}
  - {stack: a, onto: b, offset: [0.03, 0.0]}
  - {wait: 1.0}
  - {turn_deg: 40}
  - {drive: 0.3}
  - {remove: c}
  - {light: 0.6}
  - {add: {id: n, type: yellow_block, xyz: [1.1, 0.0, 0.72]}}
  - {move: n, xyz: [1.2, 0.1, 0.72]}
expect:
  - {after: 3, holds: ["on(b,c)", "clear(a)"], absent: ["on(a,b)"]}
  - {at: end, holds: ["on_table(n)"]}
)yaml";

std::string WithLine(const std::string& text, const std::string& from, const std::string& to) {
  std::string s = text;
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  s.replace(pos, from.size(), to);
  return s;
}

TEST(SceneTest, ParsesEveryDocumentedField) {
  const SceneDescription s = ParseScene(kGood, "demo.yaml", ProjectCatalog());
  EXPECT_EQ(s.name, "demo");
  EXPECT_EQ(s.seed, 7u);
  ASSERT_TRUE(s.table.has_value());
  EXPECT_DOUBLE_EQ(s.table->top_z(), 0.72);
  EXPECT_NEAR(s.robot.mount_pitch_rad, 20.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(s.robot.base_yaw_rad, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.robot.base_xy_m.x(), 0.5);
  ASSERT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(*s.objects[1].on, "c");
  EXPECT_NEAR(s.objects[0].yaw_rad, 10.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ((*s.objects[3].colour)[0], 200);
  EXPECT_DOUBLE_EQ(s.objects[3].size_m->z(), 0.12);
  ASSERT_EQ(s.steps.size(), 10u);
  EXPECT_EQ(s.steps[0].kind, Step::Kind::kObserve);
  EXPECT_EQ(s.steps[0].frames, 10);
  EXPECT_EQ(s.steps[2].kind, Step::Kind::kStack);
  EXPECT_EQ(s.steps[2].onto, "b");
  EXPECT_DOUBLE_EQ(s.steps[2].offset_m.x(), 0.03);
  EXPECT_DOUBLE_EQ(s.steps[3].seconds, 1.0);
  EXPECT_NEAR(s.steps[4].angle_rad, 40.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.steps[5].distance_m, 0.3);
  EXPECT_DOUBLE_EQ(s.steps[7].light_scale, 0.6);
  ASSERT_TRUE(s.steps[8].added.has_value());
  EXPECT_EQ(s.steps[8].added->type, "yellow_block");
  ASSERT_EQ(s.expects.size(), 2u);
  EXPECT_EQ(s.expects[0].after_step, 3);
  EXPECT_EQ(s.expects[0].holds[0], "on(b,c)");
  EXPECT_TRUE(s.expects[1].at_end);
  EXPECT_EQ(s.expects[1].after_step, 10);
}

void ExpectError(const std::string& text, const std::string& what) {
  try {
    ParseScene(text, "scenes/x.yaml", ProjectCatalog());
    ADD_FAILURE() << "no error for: " << what;
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenes/x.yaml:")) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(what)) << e.what();
  }
}

TEST(SceneTest, MalformedYamlNamesFileAndLine) {
  ExpectError(WithLine(kGood, "  - observe: 10", "  - {observe: 10"), "malformed YAML");
}

TEST(SceneTest, UnknownTypeIsAnError) {
  ExpectError(WithLine(kGood, "type: red_block", "type: red_blok"), "unknown object type 'red_blok'");
}

TEST(SceneTest, OnNamingUnknownIdIsAnError) {
  ExpectError(WithLine(kGood, "on: c}", "on: q}"), "'on' names unknown object 'q'");
}

TEST(SceneTest, OntoNamingUnknownIdIsAnErrorWithItsLine) {
  try {
    ParseScene(WithLine(kGood, "onto: b", "onto: q"), "scenes/x.yaml", ProjectCatalog());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenes/x.yaml:17: 'onto' names unknown object 'q'"));
  }
}

TEST(SceneTest, UnquotedFactIsAnError) {
  ExpectError(WithLine(kGood, R"x(holds: ["on(b,c)", "clear(a)"])x", "holds: [on(b,c)]"),
              "must look like pred(a)");
}

TEST(SceneTest, UnknownKeyIsAnError) {
  ExpectError(WithLine(kGood, "offset: [0.03, 0.0]", "ofset: [0.03, 0.0]"), "unknown key 'ofset'");
}

TEST(SceneTest, DuplicateIdIsAnError) {
  ExpectError(WithLine(kGood, "id: a,", "id: c,"), "duplicate object id 'c'");
}

TEST(SceneTest, StepAfterRemovalCannotNameTheObject) {
  ExpectError(WithLine(kGood, "{move: n,", "{move: c,"), "'move' names unknown object 'c'");
}

TEST(SceneTest, ParametricTypeNeedsSize) {
  ExpectError(WithLine(kGood, "size: [0.08, 0.05, 0.12], ", ""), "needs 'size'");
}

TEST(SceneTest, ExpectAfterBeyondLastStepIsAnError) {
  ExpectError(WithLine(kGood, "{after: 3,", "{after: 11,"), "'after' must name a step from 1 to 10");
}

TEST(SceneTest, MissingFileIsAnError) {
  try {
    LoadScene("/nonexistent/scene.yaml", ProjectCatalog());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scene.yaml: cannot open file"));
  }
}

TEST(SceneTest, WrittenSceneReadsBackTheSame) {
  const SceneDescription a = ParseScene(
      WithLine(kGood, "  - {at: end, holds: [\"on_table(n)\"]}",
               "  - {at: end, holds: [\"on_table(n)\"]}\n  - {after: 2, failed: [GraspFailure]}"),
      "demo.yaml", ProjectCatalog());
  const std::string text = SceneToYaml(a);
  const SceneDescription b = ParseScene(text, "written.yaml", ProjectCatalog());
  EXPECT_EQ(SceneToYaml(b), text);  // a fixed point
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].id, b.objects[i].id);
    EXPECT_EQ(a.objects[i].on, b.objects[i].on);
    EXPECT_NEAR(a.objects[i].yaw_rad, b.objects[i].yaw_rad, 1e-9);
    if (a.objects[i].xyz_m) {
      EXPECT_TRUE(a.objects[i].xyz_m->isApprox(*b.objects[i].xyz_m, 1e-9));
    }
  }
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) EXPECT_EQ(a.steps[i].kind, b.steps[i].kind);
  EXPECT_NEAR(b.steps[7].light.intensity, a.steps[7].light.intensity, 1e-9);  // light: 0.6
  EXPECT_NEAR(b.robot.base_yaw_rad, a.robot.base_yaw_rad, 1e-9);
  ASSERT_EQ(b.expects.size(), 3u);
  EXPECT_EQ(b.expects[2].failed, std::vector<std::string>{"GraspFailure"});
}

TEST(SceneTest, SeedTakesTheWhole64BitRangeAndNothingElse) {
  EXPECT_EQ(ParseScene(WithLine(kGood, "seed: 7", "seed: 18446744073709551615"), "s.yaml",
                       ProjectCatalog())
                .seed,
            18446744073709551615ull);
  for (const char* bad : {"seed: -1", "seed: 18446744073709551616", "seed: 1.5", "seed: x"}) {
    try {
      ParseScene(WithLine(kGood, "seed: 7", bad), "s.yaml", ProjectCatalog());
      ADD_FAILURE() << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr("s.yaml:2: 'seed' must be a whole number")) << bad;
    }
  }
}

TEST(SceneTest, AFailedExpectationNamesKnownKinds) {
  try {
    ParseScene(WithLine(kGood, "  - {at: end, holds: [\"on_table(n)\"]}", "  - {at: end, failed: [Oops]}"),
               "f.yaml", ProjectCatalog());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("GraspFailure, StackFailure or PlaceFailure"));
  }
}

TEST(SceneTest, EveryProjectSceneLoads) {
  int scenes = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(SCENECHECK_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(LoadScene(entry.path().string(), ProjectCatalog())) << entry.path();
    ++scenes;
  }
  EXPECT_GE(scenes, 2);
}


constexpr char kFaults[] = R"(name: faults
seed: 4
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}
  - {id: b, type: blue_block, on: a}
steps:
  - {push: b, impulse: [0.0, 0.05, 0.0], at_height: 0.05, observe: 20}
  - {bump: [0.8, 0.0, 0.0], duration: 0.04, observe: 20}
  - {pick: a}
  - {slip: a, observe: 5}
  - {drop_frames: 7}
  - {depth_holes: 0.25, observe: 3}
  - {camera_error: {roll_deg: 0.0, pitch_deg: 3.0, yaw_deg: -1.0}, observe: 4}
  - {odometry_drift: {xy: [0.02, -0.01], yaw_deg: 1.5}, observe: 2}
stack:
  rel.on_max_gap_m: 0.03
  kb.unseen_decay: 0.9
)";

TEST(SceneTest, FailureInjectionStepsAndTheStackSectionReadBackTheSame) {
  const SceneDescription a = ParseScene(kFaults, "faults.yaml", ProjectCatalog());
  ASSERT_EQ(a.steps.size(), 8u);
  using K = Step::Kind;
  EXPECT_EQ(a.steps[0].kind, K::kPush);
  EXPECT_TRUE(a.steps[0].impulse_Ns.isApprox(Eigen::Vector3d(0.0, 0.05, 0.0)));
  EXPECT_DOUBLE_EQ(a.steps[0].at_height_m, 0.05);
  EXPECT_EQ(a.steps[1].kind, K::kBump);
  EXPECT_DOUBLE_EQ(a.steps[1].duration_s, 0.04);
  EXPECT_EQ(a.steps[3].kind, K::kSlip);
  EXPECT_EQ(a.steps[4].dropped_frames, 7);
  EXPECT_DOUBLE_EQ(a.steps[5].hole_fraction, 0.25);
  EXPECT_NEAR(a.steps[6].camera_error_rad[1], 3.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(a.steps[7].drift_yaw_rad, 1.5 * M_PI / 180.0, 1e-12);
  ASSERT_EQ(a.stack.size(), 2u);
  EXPECT_EQ(a.stack[0].name, "rel.on_max_gap_m");
  EXPECT_EQ(a.stack[0].value, "0.03");
  const std::string text = SceneToYaml(a);
  const SceneDescription b = ParseScene(text, "written.yaml", ProjectCatalog());
  EXPECT_EQ(SceneToYaml(b), text);
  ASSERT_EQ(b.steps.size(), a.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    EXPECT_EQ(b.steps[i].kind, a.steps[i].kind) << i;
    EXPECT_EQ(b.steps[i].frames, a.steps[i].frames) << i;
  }
  EXPECT_TRUE(b.steps[6].camera_error_rad.isApprox(a.steps[6].camera_error_rad, 1e-9));
  EXPECT_TRUE(b.steps[7].drift_xy_m.isApprox(a.steps[7].drift_xy_m, 1e-9));
  ASSERT_EQ(b.stack.size(), 2u);
  EXPECT_EQ(b.stack[1].name, "kb.unseen_decay");
}

TEST(SceneTest, FailureInjectionStepsCheckTheirValues) {
  const std::string good(kFaults);
  const std::vector<std::pair<std::string, std::string>> bad{
      {"{depth_holes: 0.25, observe: 3}", "{depth_holes: 0, observe: 3}"},
      {"{depth_holes: 0.25, observe: 3}", "{depth_holes: 1.5}"},
      {"{drop_frames: 7}", "{drop_frames: 0}"},
      {"duration: 0.04,", "duration: -1,"},
      {"pitch_deg: 3.0", "pitch_deg: 90"},
      {"yaw_deg: 1.5}", "yaw_deg: 1.5, z: 1}"},
      {"{push: b,", "{push: q,"},
      {"at_height: 0.05", "at_height: -0.05"},
  };
  for (const auto& [from, to] : bad) {
    try {
      ParseScene(WithLine(good, from, to), "f.yaml", ProjectCatalog());
      ADD_FAILURE() << to;
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr("f.yaml:")) << to;
    }
  }
  // A bump jolts the table: a scene on the ground has none.
  std::string ground = WithLine(good, "support: table", "support: ground");
  ground = WithLine(ground, "table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}\n", "");
  try {
    ParseScene(ground, "g.yaml", ProjectCatalog());
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'bump' jolts the table"));
  }
}

// What the fuzzer found: messages that quoted input across lines, and yaml-cpp's own
// words without the file.
TEST(SceneTest, EveryRefusalIsOneLineWithTheFileWhateverTheInputHolds) {
  const std::vector<std::string> texts{
      "name: \"a\\\n\"\n",            // an escape the YAML parser refuses, quoted
      "name: x\nobjects: [{id: a, type: \"red_\\tblock\", xyz: [0, 0, 0]}]\n",
      "name: [1]\n",                   // a sequence where a string belongs
      "name: x\nsupport: {a: 1}\n",     // a mapping where a string belongs
      "name: x\nobjects: [[1]]\n",
  };
  for (const std::string& text : texts) {
    try {
      ParseScene(text, "f.yaml", ProjectCatalog());
      ADD_FAILURE() << text;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("f.yaml:", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

TEST(SceneTest, ScenesBuiltInCodeAreCheckedLikeFiles) {
  SceneDescription scene;
  scene.path = "built";
  scene.name = "built";
  scene.table = TableDesc{};
  ObjectDesc a;
  a.id = "a";
  a.type = "red_block";
  a.xyz_m = Eigen::Vector3d(1.2, 0.0, 0.72);
  scene.objects = {a};
  EXPECT_NO_THROW(ValidateScene(scene, ProjectCatalog()));
  scene.objects[0].xyz_m->x() = std::nan("");
  EXPECT_THROW(ValidateScene(scene, ProjectCatalog()), std::runtime_error);
  scene.objects[0].xyz_m->x() = 1.2;
  ObjectDesc b = a;
  b.id = "b";
  b.xyz_m->y() = 0.03;  // half inside a
  scene.objects.push_back(b);
  try {
    ValidateScene(scene, ProjectCatalog());
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("object 'b' starts inside object 'a' (their boxes share 30"));
  }
  scene.objects[1].xyz_m->y() = 0.0605;  // 0.5 mm apart: resting side by side is fine
  EXPECT_NO_THROW(ValidateScene(scene, ProjectCatalog()));
}

}  // namespace
}  // namespace scenecheck::sim
