// The bad-input corpus (tests/bad_inputs/): every file there is a scene the command line
// must refuse before it writes anything, with one line that names the file, the line and
// what was expected. Each file's first line, `# expect: TEXT`, gives what that line must
// contain after the file's path (":LINE: what").

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::vector<std::string> CorpusFiles() {
  std::vector<std::string> files;
  const fs::path dir = fs::path(SCENECHECK_SOURCE_DIR) / "tests/bad_inputs/scenes";
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string Expected(const std::string& file) {
  std::ifstream in(file);
  std::string first;
  std::getline(in, first);
  const std::string tag = "# expect: ";
  return first.rfind(tag, 0) == 0 ? first.substr(tag.size()) : std::string();
}

class BadSceneTest : public scenecheck::testing::CliFixture,
                     public ::testing::WithParamInterface<std::string> {};

TEST_P(BadSceneTest, IsRefusedInOneLineBeforeAnyOutput) {
  const std::string file = GetParam();
  const std::string expected = Expected(file);
  ASSERT_FALSE(expected.empty()) << file << " has no '# expect: ' first line";
  const fs::path json = dir_ / "r.json", out = dir_ / "out";
  const scenecheck::testing::Outcome o =
      Cli("run --quiet " + file + " --json " + json.string() + " --out " + out.string());
  EXPECT_EQ(o.status, 2) << o.out << o.err;
  EXPECT_THAT(o.err, StartsWith("scenecheck: " + file + expected)) << o.err;
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_TRUE(o.out.empty()) << o.out;
  EXPECT_FALSE(fs::exists(json));
  EXPECT_FALSE(fs::exists(out));
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadSceneTest, ::testing::ValuesIn(CorpusFiles()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return fs::path(info.param).stem().string();
                         });

}  // namespace

namespace {

// A catalog mesh whose texture is missing or not an image: the run stops before any
// output, in one line naming the texture file.
class BadTextureTest : public scenecheck::testing::CliFixture {};

TEST_F(BadTextureTest, AMissingOrUnreadableTextureStopsTheRunInOneLine) {
  const fs::path meshes = dir_ / "meshes";
  fs::copy(fs::path(SCENECHECK_SOURCE_DIR) / "meshes", meshes);
  const fs::path texture = meshes / "striped_box.png";
  const std::string scene =
      (fs::path(SCENECHECK_SOURCE_DIR) / "scenes/black_box_and_striped_template.yaml").string();
  const fs::path json = dir_ / "r.json", out = dir_ / "out";
  for (const char* what : {"no such file", "not an image"}) {
    fs::remove(texture);
    if (std::string(what) == "not an image") std::ofstream(texture) << "no PNG here";
    const scenecheck::testing::Outcome o =
        Cli("run --quiet " + scene + " --json " + json.string() + " --out " + out.string(),
            {{"SCENECHECK_MESHES", meshes.string()}});
    EXPECT_EQ(o.status, 2) << o.out << o.err;
    EXPECT_THAT(o.err, StartsWith("scenecheck: " + texture.string() + ": cannot read texture: " + what))
        << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_FALSE(fs::exists(json));
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
