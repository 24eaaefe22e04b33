// `scenecheck gen` as a user meets it: BOP files that parse and agree with the poses,
// shards that add up to one run byte for byte, a killed run that resumes, and bad input
// that gives one line on stderr, exit status 2 and no output.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using Json = nlohmann::json;

using scenecheck::testing::Files;
using scenecheck::testing::Outcome;
using scenecheck::testing::Slurp;

// Three objects well apart (nothing occludes anything from most views), a small image so
// that the tests stay fast; the sensor model is the Xtion's.
constexpr char kScene[] = R"yaml(name: gen_test
seed: 9
support: table
table: {size: [0.8, 0.6, 0.72], xyz: [1.3, 0.0, 0.0]}
robot:
  camera: {preset: xtion, width: 320, height: 240}
objects:
  - {id: a, type: red_block, xyz: [1.15, -0.15, 0.72], yaw_deg: 20}
  - {id: k, type: black_box, xyz: [1.4, 0.12, 0.72]}
  - {id: u, type: unknown_box, size: [0.05, 0.05, 0.08], colour: [200, 180, 40], xyz: [1.5, -0.18, 0.72]}
)yaml";

class GenTest : public scenecheck::testing::CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    scene_ = dir_ / "scene.yaml";
    std::ofstream(scene_) << kScene;
  }

  /// `scenecheck gen ARGS`.
  Outcome GenCli(const std::string& args) const { return Cli("gen " + args); }

  Outcome Gen(const fs::path& out, const std::string& extra = "") {
    return GenCli(scene_.string() + " --frames 6 --scene-frames 2 --out " + out.string() + " " +
               extra);
  }

  void ExpectBadInput(const std::string& args, const std::string& what, const fs::path& out) {
    const Outcome o = GenCli(args);
    EXPECT_EQ(o.status, 2) << o.err;
    EXPECT_THAT(o.err, HasSubstr(what));
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_FALSE(fs::exists(out)) << out;
  }

  fs::path scene_;
};

/// Vertices (mm) of an ASCII PLY written by the project (x y z first on each line).
std::vector<cv::Point3d> PlyVertices(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  int n = 0;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ss(line);
    std::string a, b;
    ss >> a >> b;
    if (a == "element" && b == "vertex") ss >> n;
  }
  std::vector<cv::Point3d> v;
  for (int i = 0; i < n && std::getline(in, line); ++i) {
    std::istringstream ss(line);
    cv::Point3d q;
    ss >> q.x >> q.y >> q.z;
    v.push_back(q);
  }
  return v;
}

TEST_F(GenTest, BopFilesParseAndAgreeWithThePoses) {
  const fs::path out = dir_ / "ds";
  const Outcome o = Gen(out);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_TRUE(o.err.empty()) << o.err;  // no progress bar when stderr is not a terminal
  EXPECT_THAT(o.out, HasSubstr("6 frames in 3 scenes"));

  const Json camera = Json::parse(Slurp(out / "camera.json"));
  EXPECT_EQ(camera["width"], 320);
  EXPECT_EQ(camera["height"], 240);
  EXPECT_DOUBLE_EQ(camera["depth_scale"].get<double>(), 1.0);  // millimetres
  const Json models = Json::parse(Slurp(out / "models" / "models_info.json"));
  const Json info = Json::parse(Slurp(out / "scenecheck.json"));
  std::map<std::string, int> obj_id;
  for (const auto& [id, type] : info["obj_types"].items()) obj_id[type] = std::stoi(id);
  ASSERT_TRUE(obj_id.count("red_block") && obj_id.count("black_box"));
  EXPECT_FALSE(obj_id.count("unknown_box"));  // parametric: no model
  EXPECT_NEAR(models[std::to_string(obj_id["red_block"])]["size_x"].get<double>(), 60.0, 1e-3);

  int checked = 0;
  for (int scene = 0; scene < 3; ++scene) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d", scene);
    const fs::path sd = out / "train" / name;
    const Json cams = Json::parse(Slurp(sd / "scene_camera.json"));
    const Json gts = Json::parse(Slurp(sd / "scene_gt.json"));
    const Json infos = Json::parse(Slurp(sd / "scene_gt_info.json"));
    const Json facts = Json::parse(Slurp(sd / "scene_facts.json"));
    ASSERT_EQ(cams.size(), 2u);
    EXPECT_THAT(facts["facts"].get<std::vector<std::string>>(),
                ::testing::IsSupersetOf({"on_table(a)", "on_table(k)", "on_table(u)", "clear(a)"}));
    ASSERT_EQ(facts["scene"]["objects"].size(), 3u);
    for (const auto& [im, cam] : cams.items()) {
      const std::vector<double> K = cam["cam_K"];
      const std::vector<double> R_w2c = cam["cam_R_w2c"], t_w2c = cam["cam_t_w2c"];
      const Json& gt = gts[im];
      const Json& gi = infos[im];
      ASSERT_EQ(gt.size(), 2u);  // a and k; u has no model
      ASSERT_EQ(gi.size(), 2u);
      char file[32];
      std::snprintf(file, sizeof(file), "%06d.png", std::stoi(im));
      const cv::Mat rgb = cv::imread((sd / "rgb" / file).string(), cv::IMREAD_UNCHANGED);
      const cv::Mat depth = cv::imread((sd / "depth" / file).string(), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(rgb.type(), CV_8UC3);
      ASSERT_EQ(depth.type(), CV_16UC1);
      ASSERT_EQ(rgb.cols, 320);
      for (std::size_t g = 0; g < gt.size(); ++g) {
        const std::vector<double> R = gt[g]["cam_R_m2c"], t = gt[g]["cam_t_m2c"];
        const int id = gt[g]["obj_id"];
        // The object's pose agrees with the camera pose and its world pose (facts file).
        const Json& obj = facts["scene"]["objects"][g == 0 ? 0 : 1];
        const std::vector<double> R_WO = obj["R_WO"], t_WO = obj["t_WO_m"];
        for (int r = 0; r < 3; ++r) {
          double tr = t_w2c[r];
          for (int c = 0; c < 3; ++c) {
            double rc = 0.0;
            for (int k = 0; k < 3; ++k) rc += R_w2c[3 * r + k] * R_WO[3 * k + c];
            EXPECT_NEAR(rc, R[3 * r + c], 1e-9);
            tr += R_w2c[3 * r + c] * t_WO[c] * 1000.0;
          }
          EXPECT_NEAR(tr, t[r], 1e-6);
        }
        char mask_name[32];
        std::snprintf(mask_name, sizeof(mask_name), "%06d_%06zu.png", std::stoi(im), g);
        const cv::Mat mask =
            cv::imread((sd / "mask_visib" / mask_name).string(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(mask.type(), CV_8UC1);
        const int visib = cv::countNonZero(mask);
        EXPECT_EQ(visib, gi[g]["px_count_visib"].get<int>());
        if (gi[g]["visib_fract"].get<double>() < 0.999) continue;
        // Model points projected with scene_gt + scene_camera land on the mask.
        char ply[32];
        std::snprintf(ply, sizeof(ply), "obj_%06d.ply", id);
        int on = 0, total = 0;
        for (const cv::Point3d& p : PlyVertices(out / "models" / ply)) {
          const double x = R[0] * p.x + R[1] * p.y + R[2] * p.z + t[0];
          const double y = R[3] * p.x + R[4] * p.y + R[5] * p.z + t[1];
          const double z = R[6] * p.x + R[7] * p.y + R[8] * p.z + t[2];
          const int u = static_cast<int>(std::lround(K[0] * x / z + K[2]));
          const int v = static_cast<int>(std::lround(K[4] * y / z + K[5]));
          ++total;
          bool hit = false;  // within a pixel: vertices lie on the silhouette's edge
          for (int dv = -1; dv <= 1 && !hit; ++dv) {
            for (int du = -1; du <= 1 && !hit; ++du) {
              const int uu = u + du, vv = v + dv;
              hit = uu >= 0 && vv >= 0 && uu < mask.cols && vv < mask.rows &&
                    mask.at<std::uint8_t>(vv, uu) == 255;
            }
          }
          on += hit ? 1 : 0;
        }
        EXPECT_EQ(on, total) << sd << " " << im << " object " << g;
        // Depth on the mask: the object's distance, in units of depth_scale mm.
        const double ds = cam["depth_scale"];
        std::vector<double> z_mm;
        for (int v = 0; v < mask.rows; ++v) {
          for (int u = 0; u < mask.cols; ++u) {
            if (mask.at<std::uint8_t>(v, u) && depth.at<std::uint16_t>(v, u)) {
              z_mm.push_back(depth.at<std::uint16_t>(v, u) * ds);
            }
          }
        }
        ASSERT_FALSE(z_mm.empty());
        std::nth_element(z_mm.begin(), z_mm.begin() + z_mm.size() / 2, z_mm.end());
        EXPECT_NEAR(z_mm[z_mm.size() / 2], t[2], 150.0);
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 4);
}

TEST_F(GenTest, TwoShardsEqualOneRun) {
  const fs::path one = dir_ / "one", sharded = dir_ / "sharded";
  ASSERT_EQ(Gen(one).status, 0);
  const Outcome a = Gen(sharded, "--shard 0/2"), b = Gen(sharded, "--shard 1/2");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_THAT(a.out, HasSubstr("4 frames in 2 scenes"));  // scenes 0 and 2
  EXPECT_THAT(b.out, HasSubstr("2 frames in 1 scenes"));  // scene 1
  const auto x = Files(one), y = Files(sharded);
  ASSERT_EQ(x.size(), y.size());
  EXPECT_GT(x.size(), 40u);
  for (const auto& [path, bytes] : x) {
    ASSERT_TRUE(y.count(path)) << path;
    EXPECT_TRUE(y.at(path) == bytes) << path;
  }
  // Shard 1 alone writes its scene and nothing of the others'.
  const fs::path only = dir_ / "only1";
  ASSERT_EQ(Gen(only, "--shard 1/2").status, 0);
  for (const auto& [path, bytes] : Files(only)) {
    EXPECT_EQ(path.rfind("train/000001/", 0), 0u) << path;
    EXPECT_TRUE(x.at(path) == bytes) << path;
  }
}

TEST_F(GenTest, TwoProcessesIntoOneFolderShareTheWorkAndWriteOneRunsFiles) {
  const fs::path one = dir_ / "one", shared = dir_ / "shared";
  const std::string args = scene_.string() + " --frames 40 --scene-frames 2 --out ";
  ASSERT_EQ(GenCli(args + one.string()).status, 0);
  // Two unsharded runs at once: each BOP scene is written by the one that locks it first.
  const std::string gen = std::string(SCENECHECK_CLI) + " gen " + args + shared.string();
  const std::string both = "(" + gen + " >" + (dir_ / "a.txt").string() + " 2>&1 & " + gen +
                           " >" + (dir_ / "b.txt").string() + " 2>&1 & wait %1 && wait %2)";
  ASSERT_EQ(std::system(("/bin/sh -c '" + both + "'").c_str()), 0)
      << Slurp(dir_ / "a.txt") << Slurp(dir_ / "b.txt");
  const std::string a = Slurp(dir_ / "a.txt"), b = Slurp(dir_ / "b.txt");
  EXPECT_THAT(a, HasSubstr("40 frames in 20 scenes")) << a;
  EXPECT_THAT(b, HasSubstr("40 frames in 20 scenes")) << b;
  // Every frame written once: what one wrote, the other found there.
  auto written = [](const std::string& out) {
    const std::size_t at = out.find("scenes (");
    return at == std::string::npos ? -1 : std::stoi(out.substr(at + 8));
  };
  EXPECT_EQ(written(a) + written(b), 40) << a << b;
  const auto x = Files(one), y = Files(shared);
  ASSERT_EQ(x.size(), y.size());
  for (const auto& [path, bytes] : x) {
    ASSERT_TRUE(y.count(path)) << path;
    EXPECT_TRUE(y.at(path) == bytes) << path;
  }
}

// Slurm's job array variables, set for one scope (the CLI inherits them) and removed.
class SlurmArrayTask {
 public:
  explicit SlurmArrayTask(const std::map<std::string, std::string>& vars) : vars_(vars) {
    for (const auto& [k, v] : vars_) ::setenv(k.c_str(), v.c_str(), 1);
  }
  ~SlurmArrayTask() {
    for (const auto& [k, v] : vars_) ::unsetenv(k.c_str());
  }

 private:
  std::map<std::string, std::string> vars_;
};

TEST_F(GenTest, ASlurmArrayTaskIsTheShardWhenNoneIsGiven) {
  ASSERT_EQ(Gen(dir_ / "one").status, 0);
  const auto x = Files(dir_ / "one");
  {
    // Task 5 of an array 4-5: the second of two shards.
    SlurmArrayTask task({{"SLURM_ARRAY_TASK_ID", "5"}, {"SLURM_ARRAY_TASK_MIN", "4"},
                         {"SLURM_ARRAY_TASK_COUNT", "2"}});
    const Outcome o = Gen(dir_ / "slurm");
    ASSERT_EQ(o.status, 0) << o.err;
    EXPECT_THAT(o.out, HasSubstr("gen: shard 1/2 from the Slurm job array"));
    const auto files = Files(dir_ / "slurm");
    EXPECT_FALSE(files.empty());
    for (const auto& [path, bytes] : files) {
      EXPECT_EQ(path.rfind("train/000001/", 0), 0u) << path;
      EXPECT_TRUE(x.at(path) == bytes) << path;
    }
    // --shard given wins over the scheduler's.
    const Outcome given = Gen(dir_ / "given", "--shard 0/1");
    ASSERT_EQ(given.status, 0) << given.err;
    EXPECT_THAT(given.out, Not(HasSubstr("from the Slurm job array")));
    EXPECT_EQ(Files(dir_ / "given").size(), x.size());
  }
  {
    SlurmArrayTask task({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "2"}});
    ExpectBadInput(scene_.string() + " --frames 2 --out " + (dir_ / "never").string(),
                   "SLURM_ARRAY_TASK_ID=2 is not one of the array's 2 tasks", dir_ / "never");
  }
}

TEST_F(GenTest, KilledRunResumesToTheSameFiles) {
  const fs::path ref = dir_ / "ref", run = dir_ / "run";
  ASSERT_EQ(Gen(ref).status, 0);
  ASSERT_EQ(Gen(run).status, 0);
  // What a run killed in the middle of scene 1 leaves: its in-progress marker, some
  // frames, a temporary file, no per-scene truth.
  const fs::path s1 = run / "train" / "000001";
  const Json facts = Json::parse(Slurp(s1 / "scene_facts.json"));
  std::ofstream(s1 / ".gen_partial.json") << Json{{"run", facts["run"]}}.dump();
  for (const char* f : {"scene_facts.json", "scene_gt.json", "scene_gt_info.json",
                        "scene_camera.json", "rgb/000001.png", "mask_visib/000001_000001.png"}) {
    fs::remove(s1 / f);
  }
  std::ofstream(s1 / "depth" / ".000001.png.tmp") << "half a PNG";
  const Outcome o = Gen(run);
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("(1 written, 5 already there)"));
  const auto x = Files(ref), y = Files(run);
  ASSERT_EQ(x.size(), y.size());
  for (const auto& [path, bytes] : x) {
    ASSERT_TRUE(y.count(path)) << path;
    EXPECT_TRUE(y.at(path) == bytes) << path;
  }
  // A finished run is left alone.
  EXPECT_THAT(Gen(run).out, HasSubstr("(0 written, 6 already there)"));
}

TEST_F(GenTest, FolderOfAnotherRunIsRefusedNotMixed) {
  const fs::path out = dir_ / "ds";
  ASSERT_EQ(Gen(out).status, 0);
  const auto before = Files(out);
  const Outcome o = Gen(out, "--seed 12345");
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, HasSubstr("written by a gen run with other parameters"));
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_TRUE(Files(out) == before);
}

TEST_F(GenTest, BadInputIsOneLineExitTwoAndNoOutput) {
  const fs::path file = dir_ / "plain.txt";
  std::ofstream(file) << "not a directory";
  const std::string s = scene_.string() + " --frames 2 ";
  // An output path below a regular file: cannot be created (root ignores permissions).
  ExpectBadInput(s + "--out " + (file / "ds").string(), (file / "ds").string(), file / "ds");
  EXPECT_EQ(Slurp(file), "not a directory");
  ExpectBadInput(s + "--out " + file.string(), "exists and is not a directory", dir_ / "none");
  const fs::path out = dir_ / "never";
  ExpectBadInput(s + "--shard 2/2 --out " + out.string(), "--shard '2/2': expected I/N", out);
  ExpectBadInput(s + "--shard x --out " + out.string(), "--shard 'x'", out);
  ExpectBadInput(s + "--png-level 12 --out " + out.string(), "--png-level 12", out);
  ExpectBadInput(scene_.string() + " --frames 0 --out " + out.string(), "--frames 0", out);
  ExpectBadInput("nothing.yaml --frames 2 --out " + out.string(), "nothing.yaml: cannot open file",
                 out);
  const fs::path bad = dir_ / "bad.yaml";
  std::ofstream(bad) << "name: bad\nobjects:\n  - {id: a, type: red_blok, xyz: [1, 0, 0]}\n";
  ExpectBadInput(bad.string() + " --frames 2 --out " + out.string(),
                 "bad.yaml:3: unknown object type 'red_blok'", out);
  ExpectBadInput("random:colour=red --frames 2 --out " + out.string(), "unknown key 'colour'", out);
  ExpectBadInput("random:kind=free,objects=40 --frames 2 --out " + out.string(),
                 "cannot place 40 objects", out);
}

TEST_F(GenTest, GeneratorWritesADifferentRandomSceneEachBopScene) {
  const fs::path out = dir_ / "ds";
  const Outcome o =
      GenCli("random:kind=towers,objects=3,towers=1,camera=ideal --frames 2 "
          "--scene-frames 1 --out " +
          out.string());
  ASSERT_EQ(o.status, 0) << o.err;
  const Json a = Json::parse(Slurp(out / "train" / "000000" / "scene_facts.json"));
  const Json b = Json::parse(Slurp(out / "train" / "000001" / "scene_facts.json"));
  EXPECT_NE(a["scene"]["objects"], b["scene"]["objects"]);
  for (const Json* j : {&a, &b}) {
    const std::vector<std::string> facts = (*j)["facts"];
    const auto ons = std::count_if(facts.begin(), facts.end(),
                                   [](const std::string& f) { return f.rfind("on(", 0) == 0; });
    EXPECT_GE(ons, 1);
    // Each on carries its stability, and a stable one is also a fact.
    ASSERT_EQ((*j)["stability"].size(), static_cast<std::size_t>(ons));
    for (const Json& s : (*j)["stability"]) {
      std::string stable = s["on"].get<std::string>();
      stable.replace(0, 2, "stable");
      EXPECT_EQ(std::count(facts.begin(), facts.end(), stable), s["stable"].get<bool>() ? 1 : 0);
    }
  }
}

}  // namespace
