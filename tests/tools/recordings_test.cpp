// Recorded frames: the PCD reader (ascii, binary, LZF-compressed; bad files), the camera
// model and pose recovered from a cloud alone, and segmentation scored against labels on
// clouds made here from rendered scenes with known truth.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <unistd.h>

#include "scenecheck/harness/eval_segmentation.h"
#include "scenecheck/harness/interpret.h"
#include "scenecheck/harness/pcd.h"
#include "scenecheck/harness/recording_files.h"
#include <opencv2/imgcodecs.hpp>
#include "scenecheck/perception/camera_pose.h"
#include "scenecheck/sim/camera.h"
#include "scenecheck/sim/renderer.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/sim/world.h"
#include "project_catalog.h"

namespace scenecheck::harness {
namespace {

namespace fs = std::filesystem;

fs::path Scratch() {
  static const fs::path dir = [] {
    const fs::path p = fs::temp_directory_path() / ("scenecheck_recordings_" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string Header(const std::string& fields, const std::string& size, const std::string& type,
                   int w, int h, const std::string& data) {
  std::ostringstream s;
  s << "# .PCD v0.7\nVERSION 0.7\nFIELDS " << fields << "\nSIZE " << size << "\nTYPE " << type
    << "\nWIDTH " << w << "\nHEIGHT " << h << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << w * h
    << "\nDATA " << data << "\n";
  return s.str();
}

// LZF as PCL writes it: literal runs of up to 32 bytes and back references of 3 to 264
// bytes up to 8192 back (greedy, the longest match).
std::string LzfCompress(const std::string& in) {
  std::string out, literal;
  auto flush = [&] {
    for (std::size_t i = 0; i < literal.size(); i += 32) {
      const std::string run = literal.substr(i, 32);
      out += static_cast<char>(run.size() - 1);
      out += run;
    }
    literal.clear();
  };
  std::size_t i = 0;
  while (i < in.size()) {
    std::size_t best = 0, best_back = 0;
    for (std::size_t back = 1; back <= std::min<std::size_t>(i, 8192); ++back) {
      std::size_t n = 0;
      while (i + n < in.size() && n < 264 && in[i + n] == in[i + n - back]) ++n;
      if (n > best) {
        best = n;
        best_back = back;
      }
    }
    if (best < 3) {
      literal += in[i++];
      continue;
    }
    flush();
    const std::size_t len = best - 2, off = best_back - 1;
    if (len < 7) {
      out += static_cast<char>((len << 5) | (off >> 8));
    } else {
      out += static_cast<char>((7 << 5) | (off >> 8));
      out += static_cast<char>(len - 7);
    }
    out += static_cast<char>(off & 0xff);
    i += best;
  }
  flush();
  return out;
}

PcdCloud Grid(int w, int h) {
  PcdCloud c;
  c.width = w;
  c.height = h;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = 1.0f + 0.01f * u;
      c.xyz.emplace_back((u - 1.5f) * z / 500.0f, (v - 1.0f) * z / 500.0f, z);
      c.rgb.push_back({static_cast<std::uint8_t>(10 * u), static_cast<std::uint8_t>(20 * v), 7});
      c.label.push_back(u < 2 ? 1u : 20u);
    }
  }
  c.has_colour = true;
  c.valid = w * h;
  return c;
}

TEST(PcdTest, BinaryRoundTripKeepsPointsColoursAndLabels) {
  const PcdCloud a = Grid(4, 3);
  const std::string path = (Scratch() / "grid.pcd").string();
  WritePcd(path, a);
  const PcdCloud b = ReadPcd(path);
  ASSERT_EQ(b.width, 4);
  ASSERT_EQ(b.height, 3);
  ASSERT_EQ(b.xyz.size(), 12u);
  EXPECT_EQ(b.valid, 12);
  for (std::size_t i = 0; i < a.xyz.size(); ++i) {
    EXPECT_EQ(b.xyz[i], a.xyz[i]);
    EXPECT_EQ(b.rgb[i], a.rgb[i]);
    EXPECT_EQ(b.label[i], a.label[i]);
  }
}

TEST(PcdTest, AsciiWithNanPointsAndAFloatPackedColour) {
  float packed;
  const std::uint32_t rgb = (200u << 16) | (100u << 8) | 50u;
  std::memcpy(&packed, &rgb, 4);
  std::ostringstream body;
  body.precision(9);
  body << "0.1 0.2 1.5 " << packed << "\nnan nan nan " << packed << "\n";
  const fs::path path = Scratch() / "ascii.pcd";
  WriteText(path, Header("x y z rgb", "4 4 4 4", "F F F F", 1, 2, "ascii") + body.str());
  const PcdCloud c = ReadPcd(path.string());
  EXPECT_EQ(c.valid, 1);
  EXPECT_FLOAT_EQ(c.xyz[0].z(), 1.5f);
  EXPECT_TRUE(std::isnan(c.xyz[1].z()));
  EXPECT_EQ(c.rgb[0], (std::array<std::uint8_t, 3>{200, 100, 50}));
  EXPECT_TRUE(c.label.empty());
}

TEST(PcdTest, CompressedBodyIsFieldByFieldAfterLzf) {
  const PcdCloud a = Grid(8, 4);
  std::string raw;  // field-major: all x, all y, all z, all rgb, all labels
  for (int f = 0; f < 5; ++f) {
    for (std::size_t i = 0; i < a.xyz.size(); ++i) {
      std::uint32_t v;
      if (f < 3) {
        std::memcpy(&v, &a.xyz[i][f], 4);
      } else if (f == 3) {
        v = (std::uint32_t{a.rgb[i][0]} << 16) | (std::uint32_t{a.rgb[i][1]} << 8) | a.rgb[i][2];
      } else {
        v = a.label[i];
      }
      raw.append(reinterpret_cast<const char*>(&v), 4);
    }
  }
  const std::string packed = LzfCompress(raw);
  ASSERT_LT(packed.size(), raw.size());  // the labels and colours repeat: back references
  std::string file = Header("x y z rgb label", "4 4 4 4 4", "F F F U U", 8, 4, "binary_compressed");
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(packed.size()),
                                  static_cast<std::uint32_t>(raw.size())};
  file.append(reinterpret_cast<const char*>(sizes), 8);
  file += packed;
  const fs::path path = Scratch() / "compressed.pcd";
  WriteText(path, file);
  const PcdCloud b = ReadPcd(path.string());
  for (std::size_t i = 0; i < a.xyz.size(); ++i) {
    EXPECT_EQ(b.xyz[i], a.xyz[i]) << i;
    EXPECT_EQ(b.rgb[i], a.rgb[i]) << i;
    EXPECT_EQ(b.label[i], a.label[i]) << i;
  }
  // One byte less of the compressed data: corrupt, said so with the file's name.
  file.pop_back();
  WriteText(path, file);
  try {
    ReadPcd(path.string());
    FAIL() << "a truncated compressed body was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST(PcdTest, BadFilesAreOneLineNamingTheFile) {
  auto message = [](const fs::path& path) {
    try {
      ReadPcd(path.string());
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const fs::path flat = Scratch() / "flat.pcd";
  WriteText(flat, Header("x y z", "4 4 4", "F F F", 3, 1, "ascii") + "0 0 1\n0 0 1\n0 0 1\n");
  EXPECT_NE(message(flat).find("unorganised"), std::string::npos) << message(flat);
  const fs::path noz = Scratch() / "noz.pcd";
  WriteText(noz, Header("x y", "4 4", "F F", 2, 2, "ascii") + "0 0\n0 0\n0 0\n0 0\n");
  EXPECT_NE(message(noz).find("expected fields x, y and z"), std::string::npos) << message(noz);
  const fs::path short_body = Scratch() / "short.pcd";
  WriteText(short_body, Header("x y z", "4 4 4", "F F F", 2, 2, "binary") + std::string(20, '\0'));
  EXPECT_NE(message(short_body).find("truncated"), std::string::npos) << message(short_body);
  const fs::path missing = Scratch() / "missing.pcd";
  EXPECT_NE(message(missing).find(missing.string() + ": cannot open"), std::string::npos);
  const fs::path text = Scratch() / "text.pcd";
  WriteText(text, "hello\n");
  EXPECT_NE(message(text).find(text.string() + ": not a PCD header line"), std::string::npos)
      << message(text);
}

// What the fuzzer found: each refused in one line naming the file.
TEST(PcdTest, MalformedHeadersFoundByFuzzingAreRefused) {
  const std::vector<std::pair<std::string, std::string>> cases{
      // A line of spaces in the header (was a read before the start of an empty list).
      {"VERSION 0.7\n   \n" + Header("x y z", "4 4 4", "F F F", 2, 2, "ascii") +
           "0 0 1\n0 0 1\n0 0 1\n0 0 1\n",
       ""},
      // An integer field's value beyond any integer (was undefined behaviour).
      {Header("x y z label", "4 4 4 4", "F F F U", 2, 2, "ascii") +
           "0 0 1 1e300\n0 0 1 1\n0 0 1 1\n0 0 1 1\n",
       "is not a whole number"},
      // WIDTH x HEIGHT past int (was an overflow, then a huge allocation).
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 100000\nHEIGHT 100000\n"
       "DATA binary\n",
       "beyond any sensor's image"},
  };
  int k = 0;
  for (const auto& [text, reason] : cases) {
    const fs::path path = Scratch() / ("fuzzed" + std::to_string(k++) + ".pcd");
    WriteText(path, text);
    try {
      const PcdCloud cloud = ReadPcd(path.string());
      EXPECT_TRUE(reason.empty()) << k << ": read, expected '" << reason << "'";
      EXPECT_EQ(cloud.width * cloud.height, static_cast<int>(cloud.xyz.size()));
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path.string() + ": ", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      if (!reason.empty()) {
        EXPECT_NE(what.find(reason), std::string::npos) << what;
      }
    }
  }
}

TEST(RecordingFilesTest, ImagesAreOnlyPngJpegOrTiffAndTheDecodersWordsAreOnOurLine) {
  // OpenCV tries every decoder it has on unknown bytes; its DICOM reader aborted the
  // process on this one (found by fuzzing).
  std::string dicom = "\x89PNG\r\n\xff\xff";
  dicom += std::string(120, '\xff') + "DICMD\x01";
  auto error = [](const std::string& bytes) {
    try {
      DecodeImage(bytes, cv::IMREAD_COLOR, "f.png", "a colour image");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("decoded");
  };
  EXPECT_EQ(error(dicom), "f.png: cannot read a colour image (not a PNG, JPEG or TIFF file)");
  EXPECT_EQ(error(""), "f.png: cannot read a colour image (not a PNG, JPEG or TIFF file)");
  // A PNG whose data is damaged: libpng's own words, on the same line.
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(10, 20, 30)), png);
  std::string damaged(png.begin(), png.end());
  for (std::size_t i = 41; i < damaged.size() - 16; ++i) damaged[i] = '\x55';
  const std::string what = error(damaged);
  EXPECT_EQ(what.rfind("f.png: cannot read a colour image (", 0), 0u) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
}

TEST(RecordingFilesTest, CameraAndFactsFilesAreTypeCheckedWithFileAndKey) {
  auto error = [](const std::string& text, bool facts) {
    try {
      if (facts) {
        ParseSceneFacts(text, "scene_facts.json");
      } else {
        ParseBopCameras(text, "scene_camera.json");
      }
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  const std::string K = R"("cam_K": [577, 0, 319, 0, 577, 239, 0, 0, 1])";
  EXPECT_EQ(error("{\"0\": {" + K + "}}", false), "read");
  EXPECT_EQ(error("{\"0\": {" + K + ", \"depth_scale\": \"1\"}}", false),
            "scene_camera.json: frame 0: 'depth_scale' must be a number");
  EXPECT_EQ(error("{\"0\": {" + K + ", \"depth_scale\": -1}}", false),
            "scene_camera.json: frame 0: 'depth_scale' must be a finite number > 0 (mm per depth "
            "unit)");
  EXPECT_EQ(error("{\"0x\": {" + K + "}}", false),
            "scene_camera.json: frame key '0x' is not a frame number 0-999999");
  EXPECT_EQ(error("{\"0\": {" + K + ", \"cam_R_w2c\": [0,0,0,0,0,0,0,0,0], "
                  "\"cam_t_w2c\": [0,0,0]}}", false),
            "scene_camera.json: frame 0: 'cam_R_w2c' must be a rotation (orthonormal rows, "
            "determinant +1)");
  EXPECT_EQ(error("{\"0\": [1, 2]}", false),
            "scene_camera.json: frame 0: expected {cam_K, cam_R_w2c, ...}");
  EXPECT_EQ(error("{\"scene\": {\"objects\": [{\"id\": 3}]}}", true),
            "scene_facts.json: each object needs a string 'id'");
  EXPECT_EQ(error("{\"scene\": {\"objects\": []}, \"facts\": [1]}", true),
            "scene_facts.json: 'facts' must be a list of facts (strings)");
  EXPECT_EQ(error("{\"scene\": ", true).rfind("scene_facts.json: malformed JSON: ", 0), 0u);
}

// A rendered table scene as a recording has it: an organised cloud in the camera's frame
// (exact depth, no noise), labelled in the mOSD scheme from the true instance image.
struct Recorded {
  PcdCloud cloud;
  Eigen::Isometry3d X_WC;
  perception::CameraIntrinsics K{640, 480, 577.3, 577.3, 319.5, 239.5, 0.4, 4.0};
};

Recorded Record(const std::string& objects_yaml) {
  const sim::SceneDescription scene = sim::ParseScene(
      "name: rec\nseed: 2\nsupport: table\ntable: {size: [1.0, 0.8, 0.72], xyz: [1.3, 0.0, 0.0]}\n"
      "objects:\n" + objects_yaml, "test", ProjectCatalog());
  sim::World world(scene, ProjectCatalog());
  world.Settle();
  sim::SensorModel sensor = sim::SensorPreset("xtion");
  sim::RgbdCamera camera(sensor, sim::MakeOsMesaRenderer());
  sim::CapturedFrame capture;
  camera.Render(world, world.X_WC(), 0, &capture);
  Recorded r;
  r.X_WC = capture.X_WC;
  r.K = sensor.K;
  PcdCloud& c = r.cloud;
  c.width = sensor.K.width();
  c.height = sensor.K.height();
  c.has_colour = true;
  const float nan = std::nanf("");
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const float z = capture.images.depth.at<float>(v, u);
      const cv::Vec3b bgr = capture.images.bgr.at<cv::Vec3b>(v, u);
      const int id = capture.images.instance.at<std::uint16_t>(v, u);
      if (z > 0.0f) {
        c.xyz.push_back(sensor.K.Backproject(u, v, z).cast<float>());
        ++c.valid;
      } else {
        c.xyz.emplace_back(nan, nan, nan);
      }
      c.rgb.push_back({bgr[2], bgr[1], bgr[0]});
      c.label.push_back(z > 0.0f ? (id > 0 ? 10u * (id + 1) : 1u) : 0u);
    }
  }
  return r;
}

TEST(CameraFromCloudTest, IntrinsicsAndPoseComeBackFromTheCloudAlone) {
  const Recorded r = Record("  - {id: a, type: red_block, xyz: [1.2, 0.0, 0.72]}\n");
  const perception::CameraIntrinsics K = IntrinsicsOf(r.cloud, 0.4, 4.0, "test");
  EXPECT_NEAR(K.fx(), r.K.fx(), 0.05);
  EXPECT_NEAR(K.fy(), r.K.fy(), 0.05);
  EXPECT_NEAR(K.cx(), r.K.cx(), 0.05);
  EXPECT_NEAR(K.cy(), r.K.cy(), 0.05);

  const perception::RgbdFrame frame = FrameOf(r.cloud, K, Eigen::Isometry3d::Identity(), 0.0, 0);
  // The robot's camera sees more floor than table top: the floor is the dominant plane,
  // and the table top (a second, parallel plane above it) tells that it is the floor.
  const double camera_z = r.X_WC.translation().z();
  const auto pose = perception::EstimateCameraPose(frame.depth(), K);
  ASSERT_TRUE(pose.has_value());
  EXPECT_TRUE(pose->support_is_floor);
  EXPECT_NEAR(pose->drop_m, camera_z, 0.005);
  EXPECT_NEAR(pose->X_WC.translation().z(), camera_z, 0.005);
  const Eigen::Vector3d up_true = r.X_WC.linear().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up = pose->X_WC.linear().transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, up.dot(up_true))), 0.3 * M_PI / 180.0);
  // The table's top, seen through the estimated pose, is at its true height.
  const Eigen::Vector3d top_C = r.X_WC.inverse() * Eigen::Vector3d(1.2, 0.2, 0.72);
  EXPECT_NEAR((pose->X_WC * top_C).z(), 0.72, 0.01);

  // Told a camera height 30 cm above the floor's drop, the plane is a table 30 cm high.
  perception::CameraPoseParams known;
  known.camera_height_m = pose->drop_m + 0.3;
  const auto placed = perception::EstimateCameraPose(frame.depth(), K, known);
  ASSERT_TRUE(placed.has_value());
  EXPECT_FALSE(placed->support_is_floor);
  EXPECT_NEAR(placed->support_height_m, 0.3, 1e-9);

  // A depth image with no readings has no support.
  EXPECT_FALSE(perception::EstimateCameraPose(cv::Mat::zeros(480, 640, CV_32FC1), K).has_value());
}

// A folder of its own holding one labelled cloud, and eval segmentation's options for it
// (segmentation alone: no trained model needed).
SegmentationEvalOptions LabelledFolder(const std::string& name, const PcdCloud& cloud) {
  const fs::path dir = Scratch() / name;
  fs::create_directories(dir);
  WritePcd((dir / "scene0.pcd").string(), cloud);
  SegmentationEvalOptions options;
  options.path = dir.string();
  options.recognition = false;
  return options;
}

TEST(SegmentationEvalTest, SeparateObjectsAreFoundWholeAndAMislabelledOneIsNot) {
  const Recorded r = Record(
      "  - {id: a, type: red_block, xyz: [1.2, -0.1, 0.72]}\n"
      "  - {id: b, type: unknown_box, size: [0.10, 0.08, 0.12], colour: [40, 160, 60], xyz: [1.3, 0.15, 0.72]}\n");
  const SegmentationEvalOptions options = LabelledFolder("labelled", r.cloud);
  const fs::path dir = options.path;
  const SegmentationReport report = EvalSegmentation(options);
  ASSERT_EQ(report.scenes.size(), 1u);
  const SegmentationScene& s = report.scenes[0];
  EXPECT_TRUE(s.pose_found);
  EXPECT_EQ(s.objects, 2);
  EXPECT_EQ(s.found, 2);
  EXPECT_EQ(s.over, 0);
  EXPECT_EQ(s.under, 0);
  EXPECT_EQ(s.spurious, 0);
  EXPECT_GT(s.mean_share, 0.9);

  // Label the box as table: its segment is spurious, one object is left.
  PcdCloud relabelled = r.cloud;
  const std::uint32_t box_label = 10u * 3;  // instance 2
  for (std::uint32_t& l : relabelled.label) {
    if (l == box_label) l = 1;
  }
  WritePcd((dir / "scene0.pcd").string(), relabelled);
  const SegmentationReport wrong = EvalSegmentation(options);
  EXPECT_EQ(wrong.scenes[0].objects, 1);
  EXPECT_EQ(wrong.scenes[0].spurious, 1);

  // A cloud without labels cannot be scored.
  PcdCloud unlabelled = r.cloud;
  unlabelled.label.clear();
  WritePcd((dir / "scene0.pcd").string(), unlabelled);
  EXPECT_THROW(EvalSegmentation(options), std::runtime_error);
}

TEST(SegmentationEvalTest, TwoJobsScoreAsOne) {
  const Recorded a = Record("  - {id: a, type: red_block, xyz: [1.2, -0.1, 0.72]}\n");
  const Recorded b = Record(
      "  - {id: a, type: green_block, xyz: [1.2, 0.1, 0.72]}\n"
      "  - {id: b, type: blue_block, on: a}\n");
  SegmentationEvalOptions options = LabelledFolder("two_jobs", a.cloud);
  WritePcd((fs::path(options.path) / "scene1.pcd").string(), b.cloud);
  WritePcd((fs::path(options.path) / "scene2.pcd").string(), a.cloud);
  SegmentationReport one = EvalSegmentation(options);
  options.jobs = 2;
  SegmentationReport two = EvalSegmentation(options);
  ASSERT_EQ(one.scenes.size(), 3u);
  for (SegmentationReport* r : {&one, &two}) {
    for (SegmentationScene& s : r->scenes) s.ms = 0.0;  // times differ, nothing else
  }
  EXPECT_EQ(ToJson(two), ToJson(one));
  EXPECT_EQ(one.scenes[1].objects, 2);
}

TEST(SegmentationEvalTest, FactsOfTheLabelledObjectsRestEachOnWhatIsBeneathIt) {
  // A block on a box: the camera sees neither bottom, yet the labelled objects' facts say
  // the box is on the table and the block on the box, and the stack believes the same.
  const Recorded r = Record(
      "  - {id: b, type: unknown_box, size: [0.14, 0.10, 0.10], colour: [40, 160, 60], xyz: [1.25, 0.0, 0.72]}\n"
      "  - {id: a, type: red_block, on: b}\n");
  const SegmentationEvalOptions options = LabelledFolder("stacked", r.cloud);
  const fs::path dir = options.path;
  const SegmentationReport report = EvalSegmentation(options);
  ASSERT_EQ(report.scenes.size(), 1u);
  const SegmentationScene& s = report.scenes[0];
  const std::set<std::string> truth(s.true_facts.begin(), s.true_facts.end());
  // Instances 1 (the box) and 2 (the block) are labelled 20 and 30: objects o2 and o3.
  EXPECT_EQ(truth.count("on(o3,o2)"), 1u) << ::testing::PrintToString(s.true_facts);
  EXPECT_EQ(truth.count("on_table(o2)"), 1u);
  EXPECT_EQ(truth.count("on_table(o3)"), 0u);
  EXPECT_EQ(truth.count("clear(o3)"), 1u);
  EXPECT_EQ(truth.count("clear(o2)"), 0u);
  EXPECT_EQ(s.on.tp, 1);
  EXPECT_EQ(s.on.fp + s.on.fn, 0) << ::testing::PrintToString(s.believed_facts);
  EXPECT_EQ(s.on_table.fp + s.on_table.fn, 0) << ::testing::PrintToString(s.believed_facts);
  EXPECT_EQ(s.clear.fp + s.clear.fn, 0) << ::testing::PrintToString(s.believed_facts);

  // A tall box whose lower half a nearer one hides: its lowest seen point is far above the
  // table, and it still stands on it.
  const Recorded hidden = Record(
      "  - {id: f, type: unknown_box, size: [0.05, 0.30, 0.14], colour: [200, 60, 40], xyz: [1.05, 0.0, 0.72]}\n"
      "  - {id: t, type: unknown_box, size: [0.10, 0.10, 0.28], colour: [40, 60, 200], xyz: [1.30, 0.0, 0.72]}\n");
  float lowest = 10.0f;  // of the tall box (instance 2), seen
  for (std::size_t i = 0; i < hidden.cloud.label.size(); ++i) {
    if (hidden.cloud.label[i] == 30u) {
      lowest = std::min(lowest, static_cast<float>((hidden.X_WC * hidden.cloud.xyz[i].cast<double>()).z()));
    }
  }
  ASSERT_GT(lowest, 0.72f + 0.05f) << "the front box must hide the tall box's foot";
  WritePcd((dir / "scene0.pcd").string(), hidden.cloud);
  const SegmentationReport behind = EvalSegmentation(options);
  const std::vector<std::string>& t = behind.scenes[0].true_facts;
  EXPECT_NE(std::find(t.begin(), t.end(), "on_table(o3)"), t.end()) << ::testing::PrintToString(t);
}

TEST(InterpretPcdTest, OneFrameOfAStillSceneIsGivenTheFramesTheKbSettlesIn) {
  const Recorded r = Record(
      "  - {id: a, type: red_block, xyz: [1.2, -0.1, 0.72]}\n"
      "  - {id: b, type: unknown_box, size: [0.10, 0.08, 0.12], colour: [40, 160, 60], xyz: [1.3, 0.15, 0.72]}\n");
  const fs::path file = Scratch() / "one_frame.pcd";
  WritePcd(file.string(), r.cloud);
  ASSERT_TRUE(IsPcdRecording(file.string()));
  InterpretOptions options;
  options.recognition = false;
  options.min_range_m = 0.4;
  options.max_range_m = 4.0;
  std::string note;
  const InterpretedScene scene = InterpretPcd(file.string(), options, 0.0, &note);
  ASSERT_EQ(scene.frames.size(), 1u);
  EXPECT_TRUE(scene.pose_estimated);
  ASSERT_EQ(scene.X_WC.size(), 1u);
  EXPECT_NEAR(scene.X_WC[0].translation().z(), r.X_WC.translation().z(), 0.01) << note;
  const std::vector<std::string>& facts = scene.frames[0].believed;
  EXPECT_EQ(std::count_if(facts.begin(), facts.end(),
                          [](const std::string& f) { return f.rfind("on_table(", 0) == 0; }),
            2)
      << ::testing::PrintToString(facts);

  // Given once, segmentation's weight (0.25) stays under the report threshold (0.3).
  options.repeat = 1;
  const InterpretedScene once = InterpretPcd(file.string(), options);
  EXPECT_TRUE(once.frames[0].objects.empty());

  // --out: the overlay and the map of the frame, images a person can check.
  options.repeat = 0;
  options.out_dir = (Scratch() / "views").string();
  InterpretPcd(file.string(), options);
  const cv::Mat overlay = cv::imread((Scratch() / "views" / "overlay" / "000000.png").string());
  const cv::Mat map = cv::imread((Scratch() / "views" / "map" / "000000.png").string());
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.cols, r.cloud.width);
  ASSERT_FALSE(map.empty());
  // The overlay differs from the colour image where the boxes are drawn.
  const perception::RgbdFrame frame = FrameOf(r.cloud, r.K, r.X_WC, 0.0, 0);
  cv::Mat diff;
  cv::absdiff(overlay, frame.rgb(), diff);
  EXPECT_GT(cv::countNonZero(diff.reshape(1)), 100);
}

TEST(InterpretPcdTest, ReadingsOutsideTheSensorsRangeAreCountedAndIgnored) {
  cv::Mat depth(2, 4, CV_32FC1, cv::Scalar(0.0f));
  depth.at<float>(0, 0) = 0.3f;  // too near
  depth.at<float>(0, 1) = 1.0f;
  depth.at<float>(0, 2) = 2.0f;
  depth.at<float>(1, 3) = 5.0f;  // too far; the four zeros are no readings
  EXPECT_DOUBLE_EQ(OutsideRangeShare(depth, 0.5, 4.0), 0.5);
  EXPECT_DOUBLE_EQ(OutsideRangeShare(cv::Mat::zeros(2, 2, CV_32FC1), 0.5, 4.0), 0.0);

  // The robot's camera sees its table about 1.1 m away: a range from 2 m leaves only the
  // floor, and the objects on the table are not believed.
  const Recorded r = Record("  - {id: a, type: red_block, xyz: [1.2, -0.1, 0.72]}\n");
  const fs::path file = Scratch() / "range.pcd";
  WritePcd(file.string(), r.cloud);
  InterpretOptions options;
  options.recognition = false;
  const InterpretedScene all = InterpretPcd(file.string(), options);
  ASSERT_EQ(all.outside_range.size(), 1u);
  EXPECT_EQ(all.frames[0].objects.size(), 1u);
  options.min_range_m = 2.0;
  const InterpretedScene far = InterpretPcd(file.string(), options);
  EXPECT_GT(far.outside_range[0], all.outside_range[0] + 0.3);  // the table and its block
  EXPECT_TRUE(far.frames[0].objects.empty());
}

TEST(InterpretTumTest, ATumFolderIsOneSequenceAndAnAbsentImageIsNamed) {
  const Recorded r = Record("  - {id: a, type: red_block, xyz: [1.2, -0.1, 0.72]}\n");
  const fs::path dir = Scratch() / "tum";
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  cv::Mat bgr(r.cloud.height, r.cloud.width, CV_8UC3), depth(r.cloud.height, r.cloud.width, CV_16UC1);
  for (int v = 0; v < r.cloud.height; ++v) {
    for (int u = 0; u < r.cloud.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * r.cloud.width + u;
      const auto& c = r.cloud.rgb[i];
      bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(c[2], c[1], c[0]);
      const float z = r.cloud.xyz[i].z();
      depth.at<std::uint16_t>(v, u) =
          z > 0.0f && z < 13.0f ? static_cast<std::uint16_t>(std::lround(z * 5000.0)) : 0;
    }
  }
  cv::imwrite((dir / "rgb" / "1.000.png").string(), bgr);
  cv::imwrite((dir / "depth" / "1.010.png").string(), depth);
  cv::imwrite((dir / "depth" / "1.043.png").string(), depth);
  WriteText(dir / "rgb.txt", "# color images\n1.000 rgb/1.000.png\n");
  WriteText(dir / "depth.txt", "# depth maps\n1.010 depth/1.010.png\n1.043 depth/1.043.png\n");
  ASSERT_TRUE(IsTumRecording(dir.string()));
  TumIntrinsics K;
  K.fx = r.K.fx();
  K.fy = r.K.fy();
  K.cx = r.K.cx();
  K.cy = r.K.cy();
  InterpretOptions options;
  options.recognition = false;
  const InterpretedScene scene = InterpretTum(dir.string(), options, K);
  ASSERT_EQ(scene.frames.size(), 2u);
  EXPECT_NEAR(scene.X_WC[0].translation().z(), r.X_WC.translation().z(), 0.01);
  // Two frames of segmentation alone (0.25 each): the block is believed.
  ASSERT_EQ(scene.frames[1].objects.size(), 1u);
  EXPECT_NEAR(scene.frames[1].objects[0].xyz_m.z(), 0.75, 0.01);

  WriteText(dir / "depth.txt", "1.010 depth/1.010.png\n1.043 depth/missing.png\n");
  try {
    InterpretTum(dir.string(), options, K);
    FAIL() << "an absent image was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "depth.txt").string() + ":2: "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.png: no such image"), std::string::npos);
  }
}

}  // namespace
}  // namespace scenecheck::harness
