// The scenecheck command line as a user meets it: exit codes, one-line errors that name
// the file and what was expected, no half-written output, and the JSON keys the README documents.

#include <sys/wait.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using scenecheck::testing::Outcome;
using scenecheck::testing::Files;
using scenecheck::testing::Slurp;

class CliTest : public scenecheck::testing::CliFixture {
 protected:
  /// Bad input: exit 2, exactly one line on stderr containing `what`, no JSON left.
  void ExpectBadInput(const std::string& args, const std::string& what) {
    const fs::path json = dir_ / "report.json";
    const Outcome o = Cli(args + " --json " + json.string());
    EXPECT_EQ(o.status, 2) << o.err;
    EXPECT_THAT(o.err, HasSubstr(what));
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_FALSE(fs::exists(json));
  }
};

const char kScene[] = R"yaml(name: cli
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: a, type: red_block, xyz: [1.15, -0.1, 0.72]}
  - {id: b, type: blue_block, xyz: [1.15, 0.1, 0.72]}
steps:
  - observe: 6
expect:
  - {after: 1, holds: ["on_table(a)", "clear(b)"]}
)yaml";

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

TEST_F(CliTest, MalformedYamlIsBadInput) {
  const auto p = Write("bad.yaml", Replace(kScene, "  - observe: 6", "  - {observe: 6"));
  ExpectBadInput("run " + p.string(), p.string() + ":");
}

TEST_F(CliTest, UnknownTypeIsBadInput) {
  const auto p = Write("bad.yaml", Replace(kScene, "type: red_block", "type: teapot"));
  ExpectBadInput("run " + p.string(), p.string() + ":5: unknown object type 'teapot'");
}

TEST_F(CliTest, OnNamingUnknownIdIsBadInput) {
  const auto p = Write("bad.yaml", Replace(kScene, "xyz: [1.15, 0.1, 0.72]", "on: zz"));
  ExpectBadInput("run " + p.string(), p.string() + ":6: 'on' names unknown object 'zz'");
}

TEST_F(CliTest, EvalSegmentationOfAMissingOrUnorganisedCloudIsBadInput) {
  ExpectBadInput("eval segmentation " + (dir_ / "none").string(),
                 (dir_ / "none").string() + ": no such file or folder");
  const auto flat = Write("flat.pcd",
                          "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\n"
                          "POINTS 2\nDATA ascii\n0 0 1\n0 0 1\n");
  ExpectBadInput("eval segmentation " + flat.string(), flat.string() + ": unorganised cloud");
}

TEST_F(CliTest, MissingSceneFileIsBadInput) {
  ExpectBadInput("run " + (dir_ / "nope.yaml").string(), "nope.yaml: cannot open file");
}

TEST_F(CliTest, MissingMeshFileIsBadInput) {
  const auto catalog = Write("catalog.yaml", R"(types:
  red_block: {mesh: missing_block.ply, colour: red, size: [0.06, 0.06, 0.06], mass: 0.15}
)");
  const auto p = Write("s.yaml", kScene);
  ExpectBadInput("--catalog " + catalog.string() + " run " + p.string(), "missing_block.ply");
}

TEST_F(CliTest, UnwritableJsonPathIsBadInput) {
  const auto p = Write("s.yaml", kScene);
  const Outcome o = Cli("run " + p.string() + " --json " + (dir_ / "no/such/dir/r.json").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("r.json: cannot write"));
}

TEST_F(CliTest, PassingSceneExitsZeroAndWritesDesignKeys) {
  const auto p = Write("s.yaml", kScene);
  const fs::path json = dir_ / "r.json";
  const Outcome o = Cli("run " + p.string() + " --json " + json.string());
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  EXPECT_THAT(o.out, HasSubstr("result: PASS"));
  const auto doc = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(doc["scene"], "cli");
  EXPECT_EQ(doc["ok"], true);
  ASSERT_EQ(doc["frames"].size(), 6u);
  const auto& f = doc["frames"].back();
  for (const char* key : {"step", "frame", "t", "believed", "truth", "objects"}) {
    EXPECT_TRUE(f.contains(key)) << key;
  }
  ASSERT_FALSE(f["objects"].empty());
  for (const char* key : {"id", "type", "colour", "confidence", "xyz", "size"}) {
    EXPECT_TRUE(f["objects"][0].contains(key)) << key;
  }
  // Both blocks stand in full view: wholly visible, most of it read in depth (the sensor
  // model reads no depth along the silhouette's edge).
  ASSERT_EQ(f["truth_objects"].size(), 2u);
  for (const auto& t : f["truth_objects"]) {
    EXPECT_NEAR(t["visible"].get<double>(), 1.0, 1e-9) << t["id"];
    EXPECT_GT(t["visible_depth"].get<double>(), 0.8) << t["id"];
    EXPECT_LE(t["visible_depth"].get<double>(), t["visible"].get<double>()) << t["id"];
  }
  // What perception handed the KB: a segment and a verified match at each block.
  int segments = 0, verified = 0;
  for (const auto& d : f["detections"]) {
    const double y = d["xyz"][1].get<double>();
    const bool at_a_block = std::abs(std::abs(y) - 0.1) < 0.02;
    segments += d["source"] == "segmentation" && at_a_block;
    verified += d["source"] == "linemod_hs" && at_a_block &&
                d["type"] == (y < 0.0 ? "red_block" : "blue_block");
  }
  EXPECT_EQ(segments, 2);
  EXPECT_EQ(verified, 2);
  // The light the frame was balanced by, at unit luminance.
  ASSERT_EQ(f["light"].size(), 3u);
  EXPECT_NEAR(0.299 * f["light"][0].get<double>() + 0.587 * f["light"][1].get<double>() +
                  0.114 * f["light"][2].get<double>(),
              1.0, 1e-9);
  EXPECT_EQ(doc["expects"][0]["index"], 0);
  EXPECT_EQ(doc["expects"][0]["ok"], true);
  EXPECT_TRUE(doc["failures"].is_array());
  EXPECT_THAT(doc["pddl"].get<std::string>(), HasSubstr("(:domain BLOCKS)"));
}

TEST_F(CliTest, FailingExpectationExitsOne) {
  const auto p = Write("s.yaml", Replace(kScene, R"x(holds: ["on_table(a)", "clear(b)"])x",
                                         R"x(holds: ["on(a,b)"])x"));
  const fs::path json = dir_ / "r.json";
  const Outcome o = Cli("run --quiet " + p.string() + " --json " + json.string());
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_THAT(o.out, HasSubstr("missing on(a,b)"));
  const auto doc = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(doc["ok"], false);
  EXPECT_EQ(doc["expects"][0]["missing"][0], "on(a,b)");
}

TEST_F(CliTest, AStackThatFallsIsAFailedActionThatTheSceneMustExpect) {
  // b stacked 4.5 cm off a's centre: its centre of mass lies past a's edge and it falls.
  const std::string falls = Replace(kScene, "  - observe: 6\n",
                                    "  - observe: 6\n  - {pick: b, observe: 2}\n"
                                    "  - {stack: b, onto: a, offset: [0.045, 0.0]}\n"
                                    "  - {wait: 1.0}\n");
  const auto p = Write("falls.yaml", falls);
  const fs::path json = dir_ / "f.json";
  Outcome o = Cli("run --quiet " + p.string() + " --json " + json.string());
  EXPECT_EQ(o.status, 1) << o.err;  // a failure nobody expected
  EXPECT_THAT(o.out, HasSubstr("failure at step 3: StackFailure <= "));
  EXPECT_THAT(o.out, HasSubstr("NOT EXPECTED"));
  auto doc = nlohmann::json::parse(Slurp(json));
  ASSERT_EQ(doc["failures"].size(), 1u);
  EXPECT_EQ(doc["failures"][0]["kind"], "StackFailure");
  EXPECT_EQ(doc["failures"][0]["expected"], false);
  EXPECT_THAT(doc["failures"][0]["detail"].get<std::string>(), HasSubstr("'b' is not on 'a'"));
  EXPECT_THAT(doc["failures"][0]["context"], ::testing::Contains("holding(b)"));

  const auto q = Write("falls_expected.yaml",
                       falls + "  - {after: 3, failed: [StackFailure]}\n");
  o = Cli("run --quiet " + q.string() + " --json " + json.string());
  EXPECT_EQ(o.status, 0) << o.out;
  doc = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(doc["failures"][0]["expected"], true);
  EXPECT_TRUE(doc["expects"][1]["not_failed"].empty());
}

TEST_F(CliTest, ProtocolOptionsOutOfRangeAreBadInput) {
  ExpectBadInput("eval relations --settle-frames 15 --frames 15", "--settle-frames must be");
  ExpectBadInput("eval relations --min-visible 1.5", "--min-visible");
  const Outcome o = Cli("eval relations --no-such-protocol-option 1");
  EXPECT_EQ(o.status, 2) << o.err;
}

TEST_F(CliTest, InterpretReadsRecordedFramesAndAgreesWithTheirTruth) {
  // A recording made by `gen` (BOP layout + our true facts), read back with no simulator.
  const auto p = Write("tower.yaml", R"yaml(name: rec
support: table
table: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}
objects:
  - {id: c, type: blue_block, xyz: [1.2, 0.0, 0.72]}
  - {id: b, type: red_block, on: c}
  - {id: f, type: yellow_block, xyz: [1.2, 0.25, 0.72]}
)yaml");
  const fs::path rec = dir_ / "rec";
  ASSERT_EQ(Cli("gen " + p.string() + " --frames 6 --out " + rec.string()).status, 0);
  const fs::path json = dir_ / "i.json";
  const Outcome o = Cli("interpret " + rec.string() + " --json " + json.string());
  EXPECT_THAT(o.out, HasSubstr("agreement with the recorded truth"));
  const auto doc = nlohmann::json::parse(Slurp(json));
  ASSERT_EQ(doc["scenes"].size(), 1u);
  const auto& last = doc["scenes"][0]["frames"].back();
  const auto believed = last["believed"].get<std::vector<std::string>>();
  EXPECT_THAT(believed, ::testing::Contains("on(b,c)"));
  EXPECT_THAT(believed, ::testing::Contains("on_table(f)"));
  EXPECT_THAT(believed, ::testing::Contains("clear(b)"));
  EXPECT_EQ(doc["scenes"][0]["frames"].size(), 6u);
}

TEST_F(CliTest, InterpretWithoutFramesIsBadInput) {
  fs::create_directories(dir_ / "empty");
  ExpectBadInput("interpret " + (dir_ / "empty").string(), "no scene folder");
}

TEST_F(CliTest, InterpretWithMissingDepthIsBadInput) {
  const auto p = Write("one.yaml", kScene);
  const fs::path rec = dir_ / "rec";
  ASSERT_EQ(Cli("gen " + p.string() + " --frames 2 --out " + rec.string()).status, 0);
  const auto scenes = fs::directory_iterator(rec / "train");
  const fs::path scene = scenes->path();
  fs::remove(scene / "depth" / "000001.png");
  ExpectBadInput("interpret " + scene.string(), "000001.png: missing frame image");
}


TEST_F(CliTest, InterpretWithAnImpossibleCameraIsBadInput) {
  const auto p = Write("one.yaml", kScene);
  const fs::path rec = dir_ / "rec";
  ASSERT_EQ(Cli("gen " + p.string() + " --frames 1 --out " + rec.string()).status, 0);
  const fs::path scene = fs::directory_iterator(rec / "train")->path();
  const fs::path camera = scene / "scene_camera.json";
  const std::string good = Slurp(camera);
  auto with = [&](const std::string& key, const nlohmann::json& value) {
    nlohmann::json doc = nlohmann::json::parse(good);
    for (auto& [id, frame] : doc.items()) frame[key] = value;
    std::ofstream(camera) << doc.dump();
  };
  with("depth_scale", -1.0);
  ExpectBadInput("interpret " + scene.string(), "'depth_scale' must be a finite number > 0");
  with("cam_R_w2c", std::vector<double>(9, 0.0));
  ExpectBadInput("interpret " + scene.string(), "'cam_R_w2c' must be a rotation");
  with("cam_K", std::vector<double>{577.3, 0, 1e12, 0, 577.3, 239.5, 0, 0, 1});
  ExpectBadInput("interpret " + scene.string(), "'cam_K' must have its principal point inside");
  std::ofstream(camera) << good;
  EXPECT_EQ(Cli("interpret --quiet " + scene.string()).status, 0);
}

TEST_F(CliTest, SetChangesTheStackAndTheSceneStackSectionToo) {
  const auto p = Write("s.yaml", kScene);
  // on_table(a) needs a's bottom within support_max_gap_m of the table: 0.1 mm is
  // less than the depth noise, so the fact is lost and the expectation fails.
  Outcome o = Cli("run --quiet " + p.string() + " --set rel.support_max_gap_m=0.0001");
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_THAT(o.out, HasSubstr("missing on_table(a)"));
  const auto q = Write("q.yaml", std::string(kScene) + "stack:\n  rel.support_max_gap_m: 0.0001\n");
  o = Cli("run --quiet " + q.string());
  EXPECT_EQ(o.status, 1) << o.err;
  // --set wins over the scene's section.
  o = Cli("run --quiet " + q.string() + " --set rel.support_max_gap_m=0.025");
  EXPECT_EQ(o.status, 0) << o.out << o.err;
}

TEST_F(CliTest, BadSettingsAreBadInputEverywhere) {
  const auto p = Write("s.yaml", kScene);
  ExpectBadInput("run " + p.string() + " --set rel.no_such_thing=1", "unknown parameter");
  ExpectBadInput("run " + p.string() + " --set nogroup.x=1", "unknown group 'nogroup'");
  ExpectBadInput("run " + p.string() + " --set rel.on_max_gap_m=-1", "out of range");
  ExpectBadInput("run " + p.string() + " --set rel.on_max_gap_m", "expected group.name=value");
  ExpectBadInput("eval relations --set seg.min_cluster_points=2.5", "expected an integer");
  ExpectBadInput("eval stability --set kb.nope=1", "unknown parameter");
  ExpectBadInput("hunt --out " + (dir_ / "h").string() + " --set match.nope=1",
                 "unknown parameter");
  ExpectBadInput("interpret " + dir_.string() + " --set kb.unseen_decay=2", "out of range");
  const auto q = Write("q.yaml", std::string(kScene) + "stack:\n  rel.nope: 1\n");
  ExpectBadInput("run " + q.string(), "q.yaml:12: stack: --set rel.nope=1: unknown parameter");
}

TEST_F(CliTest, ParamsListsEveryNameWithItsDefault) {
  Outcome o = Cli("params");
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, ::testing::ContainsRegex("rel.on_max_gap_m +0.025\n"));
  EXPECT_THAT(o.out, ::testing::ContainsRegex("seg.split_by_colour +true\n"));
  o = Cli("params kb.");
  EXPECT_EQ(o.status, 0);
  EXPECT_THAT(o.out, HasSubstr("kb.unseen_decay"));
  EXPECT_THAT(o.out, ::testing::Not(HasSubstr("rel.")));
  o = Cli("params zzz");
  EXPECT_EQ(o.status, 2);
}

TEST_F(CliTest, HuntAndMutantsRefuseBadOptions) {
  const std::string out = " --out " + (dir_ / "h").string();
  ExpectBadInput("hunt --budget 0" + out, "--budget");
  ExpectBadInput("hunt --grammar baroque" + out, "--grammar");
  ExpectBadInput("hunt --budget 5", "--out");
  ExpectBadInput("eval mutants --budget-each 0", "--budget-each");
  ExpectBadInput("eval mutants --only no-such-mutant", "unknown mutant 'no-such-mutant'");
}

TEST_F(CliTest, CommandLineErrorsAreOnePrefixedLine) {
  for (const std::string& args :
       {std::string("nosuch"), std::string("--catalog x.yaml runn s.yaml"), std::string(""),
        std::string("run"), std::string("run a.yaml b.yaml"), std::string("eval relations --frames x")}) {
    const Outcome o = Cli(args);
    EXPECT_EQ(o.status, 2) << args;
    EXPECT_THAT(o.err, ::testing::StartsWith("scenecheck: ")) << args;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << args << ": " << o.err;
  }
  EXPECT_THAT(Cli("nosuch").err, HasSubstr("unknown subcommand 'nosuch' (expected one of: run,"));
  // Range checks let NaN through: no option takes a number that is not finite.
  ExpectBadInput("eval relations --min-visible nan", "'nan': every number must be finite");
  ExpectBadInput("interpret x --camera-height=inf", "'inf': every number must be finite");
  ExpectBadInput("interpret x --intrinsics 1e999 1 1 1", "'1e999': every number must be finite");
}

TEST_F(CliTest, SeedsAreWholeNumbersAsWrittenNeverWrapped) {
  const std::string gen = " --frames 1 --out " + (dir_ / "g").string() + " random";
  ExpectBadInput("gen --seed -1" + gen, "got '-1'");
  ExpectBadInput("gen --seed 18446744073709551616" + gen, "got '18446744073709551616'");
  ExpectBadInput("eval relations --seed 1.5", "--seed: a seed must be a whole number");
  EXPECT_FALSE(fs::exists(dir_ / "g"));
}

TEST_F(CliTest, TrainRefusesACacheFolderItCannotWrite) {
  const auto file = Write("not_a_folder", "x");
  const Outcome o = Cli("train --cache " + file.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_THAT(o.err, HasSubstr(file.string() + ": cannot write the template cache there"));
  EXPECT_TRUE(o.out.empty()) << o.out;
  EXPECT_EQ(Slurp(file), "x");
}

TEST_F(CliTest, OutputThroughASymlinkKeepsTheLinkAndAProcessStreamIsWrittenInPlace) {
  const auto p = Write("s.yaml", kScene);
  // A link to a regular file: the file behind it is replaced, the link stays.
  const fs::path real = Write("real.json", "old"), link = dir_ / "link.json";
  fs::create_symlink(real, link);
  ASSERT_EQ(Cli("run --quiet " + p.string() + " --json " + link.string()).status, 0);
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(nlohmann::json::parse(Slurp(real))["scene"], "cli");
  // Standard output named by a link to /dev/stdout, and as /proc/self/fd/1: the JSON
  // arrives on stdout (here a file), which is neither replaced nor cut off.
  const fs::path to_stdout = dir_ / "stdout.json";
  fs::create_symlink("/dev/stdout", to_stdout);
  for (const std::string& target : {to_stdout.string(), std::string("/proc/self/fd/1")}) {
    const Outcome o = Cli("run " + p.string() + " --json " + target);
    ASSERT_EQ(o.status, 0) << o.err;
    EXPECT_THAT(o.out, HasSubstr("result: PASS")) << target;
    const std::size_t brace = o.out.find("\n{");
    ASSERT_NE(brace, std::string::npos) << target;
    EXPECT_EQ(nlohmann::json::parse(o.out.substr(brace + 1))["scene"], "cli") << target;
  }
  EXPECT_TRUE(fs::is_symlink(to_stdout));
}

TEST_F(CliTest, OutFolderIsWholeOrAbsent) {
  // Picking what another object stands on is refused only when the world gets there:
  // the frames of the steps before it must not be left behind.
  const auto p = Write("pick.yaml", Replace(Replace(kScene, "xyz: [1.15, 0.1, 0.72]", "on: a"),
                                            "  - observe: 6\n", "  - observe: 3\n  - pick: a\n"));
  const fs::path out = dir_ / "out";
  Outcome o = Cli("run --quiet " + p.string() + " --out " + out.string());
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_THAT(o.err, HasSubstr("cannot pick 'a': 'b' is on it"));
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
  }
  // A run that completes writes it whole; a rerun replaces it; a folder of something
  // else is refused before the run.
  const auto good = Write("good.yaml", kScene);
  ASSERT_EQ(Cli("run --quiet " + good.string() + " --out " + out.string()).status, 0);
  EXPECT_TRUE(fs::exists(out / "report.json"));
  EXPECT_TRUE(fs::exists(out / "overlay" / "000000.png")) << Files(out).size();
  ASSERT_EQ(Cli("run --quiet " + good.string() + " --out " + out.string()).status, 0);
  const fs::path other = dir_ / "other";
  fs::create_directories(other);
  Write("other/notes.txt", "mine");
  o = Cli("run --quiet " + good.string() + " --out " + other.string());
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("exists and is not an earlier output folder (no report.json)"));
  EXPECT_EQ(Slurp(other / "notes.txt"), "mine");
}

TEST_F(CliTest, AFolderGivenAsASceneIsNamedAsSuch) {
  ExpectBadInput("run " + dir_.string(), dir_.string() + ": is a folder, expected a YAML file");
}

TEST_F(CliTest, EvalRecognitionTakesAnySeed) {
  // Its trial scenes are built as structs: a seed is no longer printed into YAML text
  // whose integers overflowed above about 2100.
  const Outcome o = Cli("eval recognition --seed 40213 --trials 1 --types red_block");
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("overall precision"));
}

}  // namespace
