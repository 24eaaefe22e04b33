// Shards of eval relations and hunt (`--shard I/N` or a Slurm job array's task) joined
// by `scenecheck merge` into the whole run's report, and the mistakes merge refuses.

#include <nlohmann/json.hpp>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_support.h"

namespace scenecheck::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSource = SCENECHECK_SOURCE_DIR;
const std::string kRelations = "eval relations --scenes 6 --frames 4 --settle-frames 2 --jobs 2";

class MergeTest : public CliFixture {
 protected:
  std::string Json(const std::string& name) const { return (dir_ / name).string(); }
};

TEST_F(MergeTest, ThreeShardsOfEvalRelationsMergeIntoTheWholeRunByteForByte) {
  ASSERT_EQ(Cli(kRelations + " --json " + Json("all.json")).status, 0);
  for (int i = 0; i < 3; ++i) {
    const Outcome o = Cli(kRelations + " --shard " + std::to_string(i) + "/3 --json " +
                          Json("shard" + std::to_string(i) + ".json"));
    ASSERT_EQ(o.status, 0) << o.err;
    EXPECT_THAT(o.out, HasSubstr("shard " + std::to_string(i) + "/3 of 6"));
  }
  const nlohmann::json shard = nlohmann::json::parse(Slurp(dir_ / "shard1.json"));
  EXPECT_EQ(shard["scenes"], 2);  // scenes 1 and 4
  EXPECT_EQ(shard["scene_results"][0]["index"], 1);
  EXPECT_EQ(shard["scene_results"][1]["index"], 4);
  const Outcome o = Cli("merge " + Json("shard2.json") + " " + Json("shard0.json") + " " +
                        Json("shard1.json") + " --json " + Json("merged.json"));
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("eval relations: 6 scenes from 3 shards"));
  EXPECT_EQ(Slurp(dir_ / "merged.json"), Slurp(dir_ / "all.json"));
}

TEST_F(MergeTest, ASlurmArrayTaskIsAShardAndATaskOutsideItsArrayIsBadInput) {
  const Outcome o = Cli(kRelations + " --json " + Json("task.json"),
                        {{"SLURM_ARRAY_TASK_ID", "5"}, {"SLURM_ARRAY_TASK_COUNT", "3"},
                         {"SLURM_ARRAY_TASK_MIN", "4"}});
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("eval relations: shard 1/3 from the Slurm job array"));
  EXPECT_EQ(nlohmann::json::parse(Slurp(dir_ / "task.json"))["run"]["shard"]["index"], 1);
  const Outcome outside = Cli(kRelations, {{"SLURM_ARRAY_TASK_ID", "3"},
                                           {"SLURM_ARRAY_TASK_COUNT", "3"}});
  EXPECT_EQ(outside.status, 2);
  EXPECT_THAT(outside.err, HasSubstr("SLURM_ARRAY_TASK_ID=3 is not one of the array's 3 tasks"));
}

TEST_F(MergeTest, MergeRefusesAMissingOrRepeatedShardAndShardsOfAnotherRun) {
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(Cli(kRelations + " --shard " + std::to_string(i) + "/2 --json " +
                  Json("s" + std::to_string(i) + ".json"))
                  .status,
              0);
  }
  ASSERT_EQ(Cli(kRelations + " --seed 2 --shard 1/2 --json " + Json("seed2.json")).status, 0);
  Write("not_a_report.json", "{\"scenes\": 3}");
  const std::string out = " --json " + Json("merged.json");
  struct Case {
    std::string files, message;
  };
  for (const Case& c : {Case{Json("s0.json"), "s0.json: shard 1/2 of its run is missing"},
                        Case{Json("s0.json") + " " + Json("s0.json") + " " + Json("s1.json"),
                             "s0.json: is shard 0/2 again"},
                        Case{Json("s0.json") + " " + Json("seed2.json"),
                             "seed2.json: comes from another run than " + Json("s0.json") +
                                 " (its seed is 2, not 1)"},
                        Case{Json("not_a_report.json"), "not_a_report.json: not the --json report"},
                        Case{Json("absent.json"), "absent.json: cannot read the file"}}) {
    const Outcome o = Cli("merge " + c.files + out);
    EXPECT_EQ(o.status, 2) << c.files;
    EXPECT_THAT(o.err, HasSubstr(c.message)) << c.files;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_FALSE(fs::exists(dir_ / "merged.json")) << c.files;
  }
}

TEST_F(MergeTest, TwoShardsOfAHuntMergeIntoTheWholeHuntButItsTimes) {
  const std::string hunt = "hunt --scenes 2 --no-shrink --jobs 1 --stack-cmd '/usr/bin/python3 " +
                           kSource + "/tests/tools/stacks/believes_nothing.py'";
  ASSERT_EQ(Cli(hunt + " --out " + Json("all") + " --json " + Json("all.json")).status, 1);
  for (int i = 0; i < 2; ++i) {
    const std::string n = std::to_string(i);
    ASSERT_EQ(Cli(hunt + " --shard " + n + "/2 --out " + Json("h" + n) + " --json " +
                  Json("h" + n + ".json"))
                  .status,
              1);
  }
  ASSERT_EQ(Cli("merge " + Json("h1.json") + " " + Json("h0.json") + " --json " +
                Json("merged.json"))
                .status,
            0);
  nlohmann::json all = nlohmann::json::parse(Slurp(dir_ / "all.json"));
  nlohmann::json merged = nlohmann::json::parse(Slurp(dir_ / "merged.json"));
  ASSERT_FALSE(all["findings"].empty());
  for (nlohmann::json* doc : {&all, &merged}) {
    doc->erase("elapsed_s");
    for (auto& f : (*doc)["findings"]) f.erase("first_found_s");
  }
  EXPECT_EQ(merged, all);
}

}  // namespace
}  // namespace scenecheck::testing
