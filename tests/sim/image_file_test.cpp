// Image files: PNG through libpng must give what OpenCV's imgcodecs gives, for every
// layout a user's recording or texture may have; other formats go through the plugin.
#include "scenecheck/sim/image_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenecheck/sim/mesh.h"

namespace scenecheck::sim {
namespace {

using ::testing::HasSubstr;

// An image of `type` whose every sample differs from its neighbours (no two channels
// or rows alike), so that a swapped channel, byte order or row shows.
cv::Mat Pattern(int type, int rows = 7, int cols = 5) {
  cv::Mat m(rows, cols, type);
  cv::randu(m, 0, CV_MAT_DEPTH(type) == CV_16U ? 65535 : 255);
  return m;
}

std::string Bytes(const std::vector<std::uint8_t>& v) { return std::string(v.begin(), v.end()); }

std::string OpenCvPng(const cv::Mat& m) {
  std::vector<std::uint8_t> out;
  EXPECT_TRUE(cv::imencode(".png", m, out));
  return Bytes(out);
}

cv::Mat OpenCvDecode(const std::string& bytes, int flags) {
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())), flags);
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(ImageFile, PngOfEveryLayoutDecodesAsOpenCvDecodesIt) {
  cv::theRNG().state = 7;
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3, CV_16UC4}) {
    const std::string png = OpenCvPng(Pattern(type));
    for (const auto& [how, flags] : {std::pair{ImageRead::kUnchanged, cv::IMREAD_UNCHANGED},
                                     std::pair{ImageRead::kColour, cv::IMREAD_COLOR}}) {
      const cv::Mat ours = DecodeImage(png, how);
      const cv::Mat theirs = OpenCvDecode(png, flags);
      EXPECT_TRUE(Same(ours, theirs)) << "type " << type << " flags " << flags;
    }
  }
}

TEST(ImageFile, PngWrittenHereReadsBackExactly) {
  cv::theRNG().state = 8;
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3}) {
    const cv::Mat m = Pattern(type, 31, 17);
    for (const int level : {0, 1, 9}) {
      const std::string png = Bytes(EncodePng(m, level));
      EXPECT_TRUE(Same(DecodeImage(png, ImageRead::kUnchanged), m)) << type << " " << level;
      EXPECT_TRUE(Same(OpenCvDecode(png, cv::IMREAD_UNCHANGED), m)) << "a PNG OpenCV reads too";
    }
  }
  EXPECT_THROW(EncodePng(cv::Mat(2, 2, CV_32FC1), 1), std::invalid_argument);
  EXPECT_THROW(EncodePng(cv::Mat(2, 2, CV_8UC2), 1), std::invalid_argument);
  EXPECT_THROW(EncodePng(Pattern(CV_8UC3), 10), std::invalid_argument);
}

TEST(ImageFile, ABrokenPngIsAnErrorNotAnImage) {
  const std::string png = OpenCvPng(Pattern(CV_8UC3, 40, 40));
  // Truncated in its data, and with a corrupted image chunk.
  EXPECT_THROW(DecodeImage(png.substr(0, png.size() / 2), ImageRead::kColour), std::runtime_error);
  std::string corrupt = png;
  corrupt[corrupt.size() / 2] = static_cast<char>(corrupt[corrupt.size() / 2] ^ 0x5a);
  EXPECT_THROW(DecodeImage(corrupt, ImageRead::kColour), std::runtime_error);
  EXPECT_THROW(DecodeImage(png.substr(0, 8), ImageRead::kColour), std::runtime_error);
}

TEST(ImageFile, AHeaderClaimingMoreThan64MegapixelsIsRefused) {
  std::string png = OpenCvPng(Pattern(CV_8UC1, 1, 1));
  // IHDR's width and height (bytes 16-23) set to 10000 x 10000; the CRC is then wrong
  // too, but the size is refused first or the CRC is: either way, no 100 Mpx allocation.
  for (int k = 16; k < 24; ++k) png[static_cast<std::size_t>(k)] = 0;
  png[18] = static_cast<char>(0x27);
  png[19] = static_cast<char>(0x10);
  png[22] = static_cast<char>(0x27);
  png[23] = static_cast<char>(0x10);
  EXPECT_THROW(DecodeImage(png, ImageRead::kUnchanged), std::runtime_error);
}

TEST(ImageFile, JpegGoesThroughTheImgcodecsPlugin) {
  cv::Mat grey(24, 32, CV_8UC3, cv::Scalar(90, 140, 200));
  const std::string jpeg = Bytes(EncodeJpeg(grey, 95));
  ASSERT_GT(jpeg.size(), 3u);
  EXPECT_EQ(jpeg.substr(0, 3), "\xff\xd8\xff");
  const cv::Mat back = DecodeImage(jpeg, ImageRead::kColour);
  EXPECT_TRUE(Same(back, OpenCvDecode(jpeg, cv::IMREAD_COLOR)));
  EXPECT_LE(cv::norm(back, grey, cv::NORM_INF), 3.0) << "quality 95 of a flat image";
  EXPECT_THROW(DecodeImage("not an image at all", ImageRead::kColour), std::runtime_error);
  EXPECT_THROW(EncodeJpeg(cv::Mat(2, 2, CV_16UC1), 90), std::invalid_argument);
}

TEST(LoadMesh, AFileReadOnceIsReadAgainWhenItChanges) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("scenecheck_mesh_" + std::to_string(::getpid()) + ".ply"))
                               .string();
  const TriangleMesh box = MakeBox(Eigen::Vector3d(0.1, 0.2, 0.3), {200, 10, 10});
  WritePly(box, path, 1.0);
  const TriangleMesh first = LoadMesh(path);
  EXPECT_EQ(LoadMesh(path).positions, first.positions) << "the kept copy";
  WritePly(MakeBox(Eigen::Vector3d(0.4, 0.2, 0.3), {200, 10, 10}), path, 1.0);
  std::filesystem::last_write_time(
      path, std::filesystem::last_write_time(path) + std::chrono::seconds(1));
  const TriangleMesh second = LoadMesh(path);
  EXPECT_NEAR(second.Bounds().sizes().x(), 0.4, 1e-6) << "rewritten: read again";
  std::filesystem::remove(path);
  EXPECT_THROW(LoadMesh(path), std::runtime_error) << "gone: not served from the copy";
}

}  // namespace
}  // namespace scenecheck::sim
