// Any program as the stack (`--stack-cmd`, docs/stack-protocol.md): the Python example
// runs a scenario and is scored like the built-in stack, and a stack that crashes, hangs
// or answers what is not JSON ends the run with one line naming the frame, exit 2.

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include <gtest/gtest.h>

#include "cli_support.h"

namespace scenecheck::testing {
namespace {

const std::string kSource = SCENECHECK_SOURCE_DIR;

std::string Stack(const std::string& script) {
  return "--stack-cmd '" + kSource + "/tests/tools/stacks/" + script + "'";
}

std::string PythonStack() {
  return "--stack-cmd '/usr/bin/python3 " + kSource + "/examples/python_stack/stack.py'";
}

class ExternalStackTest : public CliFixture {};

TEST_F(ExternalStackTest, ThePythonExampleRunsTheStackFailureSceneAndIsScored) {
  const fs::path json = dir_ / "run.json";
  const Outcome o = Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml " + PythonStack() +
                        " --json " + json.string());
  ASSERT_EQ(o.status, 0) << o.out << o.err;
  const nlohmann::json run = nlohmann::json::parse(Slurp(json));
  // Scored as the built-in stack is: every frame has its believed and true facts, and the
  // scene's expectations (on, clear, holding, the StackFailure with its eq. 1 context) hold.
  ASSERT_EQ(run["frames"].size(), 76u);
  double agreement = 0.0;
  for (const auto& f : run["frames"]) agreement += f["agreement"].get<double>();
  EXPECT_GT(agreement / 76.0, 0.8);
  for (const auto& e : run["expects"]) EXPECT_TRUE(e["ok"].get<bool>()) << e.dump();
  ASSERT_EQ(run["failures"].size(), 1u);
  EXPECT_EQ(run["failures"][0]["kind"], "StackFailure");
  const auto& context = run["failures"][0]["context"];
  EXPECT_NE(std::find(context.begin(), context.end(), "on(b,c)"), context.end()) << context;
  // Objects are named after the true ones by position, as the built-in stack's are.
  const auto& last = run["frames"].back();
  std::set<std::string> names;
  for (const auto& obj : last["objects"]) names.insert(obj["id"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"a", "b", "c"}));
  EXPECT_GT(run["timing_ms_per_frame"]["stack"].get<double>(), 0.0);
  EXPECT_GT(run["timing_ms_per_frame"]["protocol"].get<double>(), 0.0);
}

TEST_F(ExternalStackTest, AStackThatBelievesNothingFailsTheSceneNotTheRun) {
  const Outcome o = Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml --stack-cmd "
                        "'/usr/bin/python3 " + kSource + "/tests/tools/stacks/believes_nothing.py'");
  EXPECT_EQ(o.status, 1) << o.out << o.err;  // a check failed: not bad input
  EXPECT_NE(o.out.find("result: FAIL, 1 of 5 expects hold"), std::string::npos) << o.out;
  // Nothing believed to point at: the pick is a failed action with the KB's empty state.
  EXPECT_NE(o.out.find("GraspFailure <= handempty"), std::string::npos) << o.out;
}

TEST_F(ExternalStackTest, AStackThatCrashesEndsTheRunNamingTheFrame) {
  const fs::path out = dir_ / "out";
  const Outcome o = Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml " +
                        Stack("crash_at_first_frame.sh") + " --out " + out.string());
  EXPECT_EQ(o.status, 2) << o.out << o.err;
  EXPECT_NE(o.err.find("frame 0: exited with status 3 before answering"), std::string::npos)
      << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_FALSE(fs::exists(out));  // no half-written output
}

TEST_F(ExternalStackTest, AStackThatHangsIsKilledAfterItsTimeout) {
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome o = Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml " +
                        Stack("hang_at_first_frame.sh") + " --stack-timeout 0.5");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(o.status, 2) << o.out << o.err;
  EXPECT_NE(o.err.find("frame 0: no answer within 0.5 s"), std::string::npos) << o.err;
  EXPECT_LT(s, 60.0);  // not the 600 s the stack sleeps: it was killed, group and all
}

TEST_F(ExternalStackTest, AMalformedAnswerEndsTheRunNamingTheFrame) {
  const Outcome o = Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml " +
                        Stack("malformed_at_third_frame.sh"));
  EXPECT_EQ(o.status, 2) << o.out << o.err;
  EXPECT_NE(o.err.find("frame 2: malformed JSON"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("belief: nothing {"), std::string::npos) << o.err;
}

TEST_F(ExternalStackTest, AStackOfAnotherProtocolVersionIsRefused) {
  const Outcome o = Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml " +
                        Stack("wrong_protocol.sh"));
  EXPECT_EQ(o.status, 2) << o.out << o.err;
  EXPECT_NE(o.err.find("hello: speaks protocol 99, the harness 1"), std::string::npos) << o.err;
}

TEST_F(ExternalStackTest, ACommandThatIsNoProgramIsBadInput) {
  const Outcome o = Cli("run --quiet " + kSource + "/scenes/stack_failure.yaml " +
                        "--stack-cmd '/nonexistent/stack --fast'");
  EXPECT_EQ(o.status, 2) << o.out << o.err;
  EXPECT_NE(o.err.find("stack '/nonexistent/stack --fast': hello:"), std::string::npos) << o.err;
}

TEST_F(ExternalStackTest, TheHuntFindsWhatAnExternalStackGetsWrong) {
  const fs::path out = dir_ / "found", json = dir_ / "hunt.json";
  const Outcome o = Cli("hunt --scenes 2 --no-shrink --jobs 1 --out " + out.string() +
                        " --json " + json.string() + " --stack-cmd '/usr/bin/python3 " +
                        kSource + "/tests/tools/stacks/believes_nothing.py'");
  ASSERT_TRUE(o.status == 0 || o.status == 1) << o.out << o.err;
  const nlohmann::json hunt = nlohmann::json::parse(Slurp(json));
  ASSERT_FALSE(hunt["findings"].empty());
  // A stack that believes nothing misses every true fact: every finding is a missing one,
  // and each is kept as a scene.
  for (const auto& f : hunt["findings"]) {
    const std::string signature = f["signature"];
    EXPECT_EQ(signature.rfind("missing-", 0), 0u) << signature;
    EXPECT_TRUE(fs::exists(out / signature / "scene.yaml")) << signature;
  }
}

TEST_F(ExternalStackTest, EvalRelationsScoresTheExternalStack) {
  const fs::path json = dir_ / "relations.json";
  const Outcome o = Cli("eval relations --scenes 3 --jobs 2 " + PythonStack() + " --json " +
                        json.string());
  ASSERT_TRUE(o.status == 0 || o.status == 1) << o.out << o.err;
  const nlohmann::json report = nlohmann::json::parse(Slurp(json));
  EXPECT_EQ(report["scenes"].get<int>(), 3) << report.dump(1).substr(0, 400);
}

}  // namespace
}  // namespace scenecheck::testing
