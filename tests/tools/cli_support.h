#pragma once
// What the command-line tests share: a scratch folder per test, running the scenecheck
// executable (SCENECHECK_CLI, set by CMake) with its output captured, and reading files.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace scenecheck::testing {

namespace fs = std::filesystem;

/// A file's bytes ("" when it cannot be read).
inline std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Every file under root: relative path -> bytes.
inline std::map<std::string, std::string> Files(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = Slurp(e.path());
  }
  return files;
}

/// How one run of the executable ended.
struct Outcome {
  int status = -1;  ///< exit status; -1 when it did not exit normally
  std::string out;
  std::string err;
};

/// A fixture with a fresh scratch folder (removed after the test) and Cli().
class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scenecheck_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->test_suite_name() + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `scenecheck ARGS` (a shell command line) and captures stdout and stderr; env
  /// is set for that run only.
  Outcome Cli(const std::string& args, const std::map<std::string, std::string>& env = {}) const {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    std::string vars;
    for (const auto& [name, value] : env) vars += name + "='" + value + "' ";
    const std::string cmd = vars + std::string(SCENECHECK_CLI) + " " + args + " >" +
                            out.string() + " 2>" + err.string();
    const int raw = std::system(cmd.c_str());
    Outcome o;
    o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    o.out = Slurp(out);
    o.err = Slurp(err);
    return o;
  }

  /// Writes text to a file in the scratch folder and returns its path.
  fs::path Write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  fs::path dir_;
};

}  // namespace scenecheck::testing
