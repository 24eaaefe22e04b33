// `scenecheck gen` at full size (CTest label `slow`): a run killed with SIGKILL in the
// middle resumes to the files of an uninterrupted run, and three shards of randomly
// generated scenes add up to one run, byte for byte.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using scenecheck::testing::Files;
using scenecheck::testing::Slurp;

// Runs append to stdout.txt and stderr.txt: a resumed run's output follows the first's.
class GenSlowTest : public scenecheck::testing::CliFixture {
 protected:
  std::string Command(const std::string& args) const {
    return std::string(SCENECHECK_CLI) + " gen " + args + " >>" + (dir_ / "stdout.txt").string() +
           " 2>>" + (dir_ / "stderr.txt").string();
  }

  int Run(const std::string& args) {
    const int raw = std::system(Command(args).c_str());
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
};

void ExpectSameFiles(const fs::path& a, const fs::path& b) {
  const auto x = Files(a), y = Files(b);
  ASSERT_EQ(x.size(), y.size());
  for (const auto& [path, bytes] : x) {
    ASSERT_TRUE(y.count(path)) << path;
    EXPECT_TRUE(y.at(path) == bytes) << path;
  }
}

TEST_F(GenSlowTest, KilledProcessResumesToTheFilesOfAnUninterruptedRun) {
  const std::string scene = std::string(SCENECHECK_SOURCE_DIR) + "/scenes/tower_three.yaml";
  const std::string args = scene + " --frames 240 --scene-frames 20 --out ";
  const fs::path ref = dir_ / "ref", run = dir_ / "run";
  ASSERT_EQ(Run(args + ref.string()), 0) << Slurp(dir_ / "stderr.txt");

  // Start the same run (the CLI itself, no shell between) and kill it once its second
  // scene is finished.
  const std::vector<std::string> argv_s{SCENECHECK_CLI,   "gen", scene,   "--frames",  "240",
                                        "--scene-frames", "20",  "--out", run.string()};
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : argv_s) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::FILE* out = std::freopen("/dev/null", "w", stdout);
    (void)out;
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const fs::path second = run / "train" / "000001" / "scene_facts.json";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  int status = 0;
  bool exited = false;
  while (!fs::exists(second) && std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  ASSERT_FALSE(exited) << "gen ended by itself, status " << status;
  ASSERT_TRUE(fs::exists(second));
  // Killed before the end: the last scene is not finished.
  ASSERT_FALSE(fs::exists(run / "train" / "000011" / "scene_facts.json"));

  ASSERT_EQ(Run(args + run.string()), 0) << Slurp(dir_ / "stderr.txt");
  EXPECT_THAT(Slurp(dir_ / "stdout.txt"), HasSubstr("already there"));
  ExpectSameFiles(ref, run);
}

TEST_F(GenSlowTest, ThreeShardsOfGeneratedScenesEqualOneRun) {
  const std::string args = "random:objects=10 --frames 60 --scene-frames 10 --seed 5 --out ";
  const fs::path one = dir_ / "one", sharded = dir_ / "sharded";
  ASSERT_EQ(Run(args + one.string()), 0) << Slurp(dir_ / "stderr.txt");
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(Run(args + sharded.string() + " --shard " + std::to_string(i) + "/3"), 0)
        << Slurp(dir_ / "stderr.txt");
  }
  ExpectSameFiles(one, sharded);
}

}  // namespace
