// The hunt's machinery on a planted failure: a `--set` mutant that breaks eq. 6 (on()
// needs footprints overlapping 20 cm deep, which no block can) makes every tower's on()
// fact missing. Shrinking must reach the same minimal scene every time, and the scene
// written for a finding must fail with `run` and pass without its expectation.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "scenecheck/harness/hunt.h"
#include "scenecheck/harness/mutants.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/harness/stack_params.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"
#include "project_catalog.h"

namespace scenecheck::harness {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;
using ::testing::Pair;

const std::vector<std::string> kPlanted{"rel.on_min_overlap_m=0.2"};
constexpr char kSignature[] = "missing-on-red_block-blue_block";

sim::SceneDescription Drawn() {
  return sim::ParseScene(R"yaml(name: planted
seed: 9
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: xtion
  mount: {xyz: [0.0, 0.0, 1.2], pitch_deg: 27.3}
  base: {xy: [0.0, 0.03], yaw_deg: 2.2}
light: {intensity: 0.7, ambient: 0.3, temperature_k: 5200}
objects:
  - {id: b, type: blue_block, xyz: [1.213, 0.047, 0.72], yaw_deg: 7}
  - {id: a, type: red_block, on: b, offset: [0.004, -0.003]}
  - {id: g, type: green_block, xyz: [1.12, -0.21, 0.72], yaw_deg: 31}
steps:
  - observe: 4
  - observe: 15
)yaml",
                         "planted.yaml", ProjectCatalog());
}

TEST(HuntTest, TheMutantFailsTheTowerAndThePlainStackDoesNot) {
  const auto mutated = RunFailures(Drawn(), ProjectCatalog(), kPlanted);
  EXPECT_THAT(mutated, Contains(Pair(kSignature, std::vector<std::string>{"on(a,b)"})));
  EXPECT_TRUE(RunFailures(Drawn(), ProjectCatalog(), {}).empty());
}

TEST(HuntTest, ShrinkingAPlantedFailureGivesTheSameMinimalSceneEveryRun) {
  int runs1 = 0, runs2 = 0;
  const sim::SceneDescription s1 = Shrink(Drawn(), kSignature, ProjectCatalog(), kPlanted, &runs1);
  const sim::SceneDescription s2 = Shrink(Drawn(), kSignature, ProjectCatalog(), kPlanted, &runs2);
  EXPECT_EQ(sim::SceneToYaml(s1), sim::SceneToYaml(s2));
  EXPECT_EQ(runs1, runs2);
  // Minimal: the tower alone, one look, at rounded poses, the plain camera and light.
  ASSERT_EQ(s1.objects.size(), 2u);
  EXPECT_EQ(s1.steps.size(), 1u);
  EXPECT_EQ(s1.seed, 1u);
  EXPECT_DOUBLE_EQ(s1.robot.mount_pitch_rad, sim::RobotDesc{}.mount_pitch_rad);
  EXPECT_DOUBLE_EQ(s1.light.intensity, sim::LightDesc{}.intensity);
  const sim::ObjectDesc* b = s1.FindObject("b");
  ASSERT_NE(b, nullptr);
  ASSERT_TRUE(b->xyz_m.has_value());
  EXPECT_NEAR(b->xyz_m->x(), 1.21, 1e-9);
  EXPECT_NEAR(b->xyz_m->y(), 0.05, 1e-9);
  EXPECT_NEAR(b->yaw_rad, 0.0, 1e-9);
}

TEST(HuntTest, AFoundSceneFailsWithRunAndPassesWithoutItsExpectation) {
  const auto dir = std::filesystem::temp_directory_path() / "scenecheck_hunt_test";
  std::filesystem::remove_all(dir);
  HuntOptions options;
  options.max_scenes = 1;
  options.grammar = "paper";  // scene 0: towers
  options.shrink = false;
  options.settings = kPlanted;
  options.out_dir = dir.string();
  const HuntReport report = Hunt(ProjectCatalog(), options);
  ASSERT_FALSE(report.findings.empty());
  bool on_missing = false;  // and what follows from it: stable, clear, near of the tower
  for (const HuntFinding& f : report.findings) {
    on_missing = on_missing || f.signature.rfind("missing-on-", 0) == 0;
    const std::string path = (dir / f.signature / "scene.yaml").string();
    ASSERT_TRUE(std::filesystem::exists(path)) << path;
    EXPECT_TRUE(std::filesystem::exists(dir / f.signature / "overlay.png"));
    sim::SceneDescription found = sim::LoadScene(path, ProjectCatalog());
    // The scene carries the setting it was found with.
    ASSERT_EQ(found.stack.size(), 1u);
    EXPECT_EQ(found.stack[0].name, "rel.on_min_overlap_m");
    const RunResult failing = RunScenario(found, ProjectCatalog(), {});
    EXPECT_FALSE(failing.ok) << f.signature;
    found.expects.clear();
    EXPECT_TRUE(RunScenario(found, ProjectCatalog(), {}).ok) << f.signature;
  }
  EXPECT_TRUE(on_missing);
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
  std::filesystem::remove_all(dir);
}

TEST(HuntTest, TwoJobsFindWhatOneFinds) {
  // Three drawn scenes with the planted mutant, no shrinking: the same signatures, seen
  // as often, in the same first scenes, whether one thread or two draw and run them.
  HuntOptions options;
  options.max_scenes = 3;
  options.grammar = "paper";
  options.shrink = false;
  options.settings = kPlanted;
  const HuntReport one = Hunt(ProjectCatalog(), options);
  ASSERT_FALSE(one.findings.empty());
  options.jobs = 2;
  const HuntReport two = Hunt(ProjectCatalog(), options);
  EXPECT_EQ(one.scenes, two.scenes);
  ASSERT_EQ(one.findings.size(), two.findings.size());
  for (std::size_t i = 0; i < one.findings.size(); ++i) {
    EXPECT_EQ(one.findings[i].signature, two.findings[i].signature);
    EXPECT_EQ(one.findings[i].times_seen, two.findings[i].times_seen);
    EXPECT_EQ(one.findings[i].first_scene, two.findings[i].first_scene);
    EXPECT_EQ(one.findings[i].facts, two.findings[i].facts);
  }
}

TEST(HuntTest, BadOptionsAreRefusedBeforeAnythingRuns) {
  HuntOptions options;
  options.budget_s = 0.0;
  EXPECT_THROW(Hunt(ProjectCatalog(), options), std::invalid_argument);
  options.budget_s = 1.0;
  options.grammar = "baroque";
  EXPECT_THROW(Hunt(ProjectCatalog(), options), std::invalid_argument);
  options.grammar = "broad";
  options.settings = {"rel.no_such=1"};
  EXPECT_THROW(Hunt(ProjectCatalog(), options), std::invalid_argument);
  options.settings.clear();
  options.jobs = 0;
  EXPECT_THROW(Hunt(ProjectCatalog(), options), std::invalid_argument);
  MutantsOptions m;
  m.only = {"no-such-mutant"};
  EXPECT_THROW(EvalMutants(ProjectCatalog(), m), std::invalid_argument);
}

TEST(HuntTest, MutantsOnTwoJobsGiveTheReportOfOne) {
  MutantsOptions m;
  m.only = {"eq8-threshold-0.9", "support-gap-2mm"};
  m.scenes_each = 2;
  m.max_shrink_runs = 4;
  auto without_times = [](std::string json) {
    nlohmann::json doc = nlohmann::json::parse(json);
    for (auto& mutant : doc["mutants"]) mutant.erase("seconds");
    return doc;
  };
  const nlohmann::json one = without_times(ToJson(EvalMutants(ProjectCatalog(), m)));
  m.jobs = 2;
  EXPECT_EQ(without_times(ToJson(EvalMutants(ProjectCatalog(), m))), one);
  ASSERT_EQ(one["mutants"].size(), 2u);
  EXPECT_EQ(one["mutants"][0]["name"], "eq8-threshold-0.9");  // in their order
  m.jobs = 0;
  EXPECT_THROW(EvalMutants(ProjectCatalog(), m), std::invalid_argument);
}

TEST(StackParamsTest, EveryNamedParameterReadsBackWhatWasSetAndBadOnesAreRefused) {
  StackConfig config;
  SetParam(&config, "rel.on_max_gap_m=0.03");
  EXPECT_DOUBLE_EQ(config.rel.on_max_gap_m, 0.03);
  SetParam(&config, "seg.split_by_colour=false");
  EXPECT_FALSE(config.seg.split_by_colour);
  SetParam(&config, "seg.min_cluster_points", "120");
  EXPECT_EQ(config.seg.min_cluster_points, 120);
  EXPECT_EQ(ParamValue(config, "rel.on_max_gap_m"), "0.03");
  // Every name can be set to the value it reads back as.
  const StackConfig defaults;
  for (const std::string& name : ParamNames()) {
    StackConfig c;
    EXPECT_NO_THROW(SetParam(&c, name, ParamValue(defaults, name))) << name;
  }
  EXPECT_GT(ParamNames().size(), 80u);
  for (const char* bad : {"rel.on_max_gap=1", "foo.bar=1", "rel.on_max_gap_m", "=1",
                          "rel.on_max_gap_m=abc", "rel.on_max_gap_m=-1",
                          "seg.min_cluster_points=2.5", "seg.split_by_colour=maybe",
                          "kb.unseen_decay=nan"}) {
    StackConfig c;
    EXPECT_THROW(SetParam(&c, bad), std::invalid_argument) << bad;
  }
  // Each mutant of the mutation score is a valid setting and changes its parameters.
  for (const Mutant& m : Mutants()) {
    ASSERT_FALSE(m.Settings().empty()) << m.name;
    for (const std::string& a : m.Settings()) {
      StackConfig c;
      SetParam(&c, a);
      const std::string name = a.substr(0, a.find('='));
      EXPECT_NE(ParamValue(c, name), ParamValue(defaults, name)) << m.name << ' ' << a;
    }
  }
  EXPECT_GE(Mutants().size(), 10u);
}

TEST(StackParamsTest, ASceneStackSectionSetsTheStackAndSettingsWinOverIt) {
  sim::SceneDescription scene = Drawn();
  scene.stack.push_back({"rel.on_max_gap_m", "0.04", 17});
  EXPECT_DOUBLE_EQ(ConfigFor(scene, {}).rel.on_max_gap_m, 0.04);
  EXPECT_DOUBLE_EQ(ConfigFor(scene, {"rel.on_max_gap_m=0.02"}).rel.on_max_gap_m, 0.02);
  scene.stack.push_back({"rel.nope", "1", 18});
  try {
    ConfigFor(scene, {});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("planted.yaml:18: stack: "));
  }
}

}  // namespace
}  // namespace scenecheck::harness
