// The dependency rules of docs/architecture.md, checked by reading #include lines:
// perception/ and kb/ never include sim/; sim/ and kb/ see only perception's light value
// types; public headers never include PCL, Bullet, GL/OSMesa or assimp; each heavy
// library stays in the translation units named here.

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = SCENECHECK_SOURCE_DIR;

struct Include {
  std::string file;  // relative to the source root
  int line;
  std::string target;
};

/// #include targets of one text.
std::vector<Include> IncludesOf(const std::string& file, std::istream& in) {
  static const std::regex re(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
  std::vector<Include> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::smatch m;
    if (std::regex_search(line, m, re)) out.push_back({file, n, m[1]});
  }
  return out;
}

std::vector<Include> IncludesUnder(const std::string& dir) {
  std::vector<Include> out;
  for (const auto& e : fs::recursive_directory_iterator(kRoot / dir)) {
    const auto ext = e.path().extension();
    if (ext != ".h" && ext != ".hpp" && ext != ".cpp" && ext != ".cc") continue;
    std::ifstream in(e.path());
    const auto inc = IncludesOf(fs::relative(e.path(), kRoot).string(), in);
    out.insert(out.end(), inc.begin(), inc.end());
  }
  return out;
}

bool IsSim(const std::string& target) {
  return target.rfind("scenecheck/sim/", 0) == 0 || target.rfind("sim/", 0) == 0;
}

bool IsHeavy(const std::string& t) {
  static const std::regex re(
      R"(^(pcl/|btBullet|Bullet|LinearMath/|BulletCollision/|BulletDynamics/|GL/|assimp/))");
  return std::regex_search(t, re);
}

std::string Where(const Include& i) {
  return i.file + ":" + std::to_string(i.line) + " includes " + i.target;
}

TEST(LayoutTest, ScannerFindsViolationsInAFabricatedFile) {
  std::istringstream text("#include <vector>\n  #include \"scenecheck/sim/world.h\"\n#include <pcl/point_types.h>\n");
  const auto inc = IncludesOf("x.cpp", text);
  ASSERT_EQ(inc.size(), 3u);
  EXPECT_FALSE(IsSim(inc[0].target));
  EXPECT_TRUE(IsSim(inc[1].target));
  EXPECT_EQ(inc[1].line, 2);
  EXPECT_TRUE(IsHeavy(inc[2].target));
}

TEST(LayoutTest, PerceptionAndKbNeverIncludeSim) {
  for (const char* dir : {"perception", "kb"}) {
    const auto inc = IncludesUnder(dir);
    EXPECT_FALSE(inc.empty()) << dir;
    for (const Include& i : inc) EXPECT_FALSE(IsSim(i.target)) << Where(i);
  }
}

TEST(LayoutTest, SimAndKbSeeOnlyPerceptionsValueTypes) {
  // They link scenecheck::perception_types (value types, the view model and the
  // output-file writer), without PCL or LINE-MOD: segmentation,
  // recognition and the pipeline are not theirs to call.
  const std::set<std::string> light{
      "scenecheck/perception/camera.h", "scenecheck/perception/rgbd_frame.h",
      "scenecheck/perception/detection.h", "scenecheck/perception/support_plane.h",
      "scenecheck/perception/output_file.h", "scenecheck/perception/one_line.h",
      "scenecheck/perception/pddl_name.h", "scenecheck/perception/view_model.h"};
  for (const char* dir : {"sim", "kb"}) {
    for (const Include& i : IncludesUnder(dir)) {
      if (i.target.rfind("scenecheck/perception/", 0) != 0) continue;
      EXPECT_EQ(light.count(i.target), 1u) << Where(i);
    }
  }
}

TEST(LayoutTest, PublicHeadersIncludeNoHeavyLibrary) {
  for (const char* dir : {"perception/include", "kb/include", "sim/include",
                          "tools/harness/include"}) {
    for (const Include& i : IncludesUnder(dir)) EXPECT_FALSE(IsHeavy(i.target)) << Where(i);
  }
}

TEST(LayoutTest, HeavyLibrariesStayInTheirTranslationUnits) {
  // PCL, Bullet, GL and assimp headers cost seconds per translation unit and must not
  // spread: each is allowed in the files listed here only.
  const std::regex pcl("^pcl/"), bullet("^(btBullet|Bullet|LinearMath/)"), gl("^GL/"),
      assimp("^assimp/");
  for (const char* dir : {"perception", "kb", "sim", "tools"}) {
    for (const Include& i : IncludesUnder(dir)) {
      const std::string& f = i.file;
      if (std::regex_search(i.target, pcl)) {
        EXPECT_EQ(f.rfind("perception/src/", 0), 0u) << Where(i);
      }
      if (std::regex_search(i.target, bullet)) {
        EXPECT_EQ(f.rfind("sim/src/", 0), 0u) << Where(i);
      }
      if (std::regex_search(i.target, gl)) {
        EXPECT_EQ(f.rfind("sim/src/renderer", 0), 0u) << Where(i);
      }
      if (std::regex_search(i.target, assimp)) {
        EXPECT_EQ(f, "sim/src/mesh.cpp") << Where(i);
      }
    }
  }
}

TEST(LayoutTest, TheCommandDoesNotLinkImgcodecs) {
  // imgcodecs is a plugin (sim/src/image_file.cpp): a process that reads and writes PNG
  // only never loads it, nor the 139 libraries it links.
  const std::string command = "ldd " + std::string(SCENECHECK_CLI) + " 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), pipe)) > 0;) out.append(buf, n);
  ASSERT_EQ(::pclose(pipe), 0) << out;
  EXPECT_THAT(out, ::testing::HasSubstr("libpng16"));
  EXPECT_THAT(out, ::testing::Not(::testing::HasSubstr("imgcodecs")));
}

}  // namespace
