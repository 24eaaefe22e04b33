// The dataset PNG encoder against OpenCV's decoder: every image kind and level decodes
// to exactly the pixels written.

#include "scenecheck/gen/png.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "scenecheck/sim/random.h"

namespace scenecheck::gen {
namespace {

cv::Mat Decode(const std::vector<std::uint8_t>& bytes) {
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data())),
      cv::IMREAD_UNCHANGED);
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

/// A noisy image with smooth structure, like a sensor's.
cv::Mat Noisy(int type, std::uint64_t seed) {
  cv::Mat m(97, 131, type);
  sim::Rng rng(seed);
  for (int v = 0; v < m.rows; ++v) {
    for (int u = 0; u < m.cols * m.channels(); ++u) {
      const int value = (u * 7 + v * 3) % 200 + rng.UniformInt(0, 20);
      if (m.depth() == CV_8U) {
        m.ptr<std::uint8_t>(v)[u] = static_cast<std::uint8_t>(value);
      } else {
        m.ptr<std::uint16_t>(v)[u] = static_cast<std::uint16_t>(value * 300 + rng.UniformInt(0, 7));
      }
    }
  }
  return m;
}

TEST(PngEncoderTest, ImagesDecodeExactlyAtEveryLevel) {
  for (int level : {0, 1, 5, 9}) {
    PngEncoder png(level);
    for (int type : {CV_8UC1, CV_8UC3, CV_16UC1}) {
      const cv::Mat image = Noisy(type, 7);
      const cv::Mat back = Decode(png.Encode(image));
      EXPECT_TRUE(Same(image, back)) << "level " << level << " type " << type;
    }
  }
  // Compression does something on noisy-but-smooth data; storing does not.
  PngEncoder stored(0), packed(1);
  const cv::Mat image = Noisy(CV_8UC3, 3);
  EXPECT_GT(stored.Encode(image).size(), image.total() * 3);
  EXPECT_LT(packed.Encode(image).size(), image.total() * 3 * 3 / 4);
}

TEST(PngEncoderTest, ZlibsFastStrategiesDecodeToTheSameImages) {
  for (const auto fast : {PngEncoder::Fast::kZlibHuffmanOnly, PngEncoder::Fast::kZlibRle}) {
    PngEncoder zlib(1, fast), own(1);
    for (int type : {CV_8UC3, CV_16UC1}) {
      const cv::Mat image = Noisy(type, 11);
      const std::vector<std::uint8_t> a = zlib.Encode(image);
      EXPECT_TRUE(Same(image, Decode(a))) << "type " << type;
      // Another deflate stream of the same rows.
      EXPECT_NE(a, own.Encode(image)) << "type " << type;
    }
  }
}

TEST(PngEncoderTest, SkewedHistogramsStayWithinDeflatesCodeLengths) {
  // Byte k appears fib(k) times: an unrestricted Huffman tree would be 24 levels deep,
  // deflate allows 15.
  std::vector<std::uint8_t> bytes;
  std::uint64_t a = 1, b = 1;
  for (int k = 0; k < 25; ++k) {
    bytes.insert(bytes.end(), a, static_cast<std::uint8_t>(10 * k));
    const std::uint64_t c = a + b;
    a = b;
    b = c;
  }
  const cv::Mat image(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data());
  PngEncoder png(1);
  EXPECT_TRUE(Same(Decode(png.Encode(image)), image));
  // One value only, and an image of a single pixel.
  const cv::Mat flat(5, 7, CV_8UC1, cv::Scalar(42));
  EXPECT_TRUE(Same(Decode(png.Encode(flat)), flat));
  const cv::Mat dot(1, 1, CV_16UC1, cv::Scalar(60000));
  EXPECT_TRUE(Same(Decode(png.Encode(dot)), dot));
}

TEST(PngEncoderTest, MasksDecodeExactly) {
  cv::Mat instance(240, 320, CV_16UC1, cv::Scalar(0));
  instance(cv::Rect(40, 30, 70, 50)).setTo(3);
  instance(cv::Rect(60, 40, 10, 300 - 240 + 10)).setTo(5);  // a hole of another id
  instance(cv::Rect(300, 100, 20, 140)).setTo(3);           // a second patch to the bottom edge
  PngEncoder png(0);
  cv::Mat expected = instance == 3;
  const cv::Rect rows(0, 30, 320, 210);
  EXPECT_TRUE(Same(Decode(png.EncodeMask(instance, 3, rows)), expected));
  // The whole image as the hint, an empty mask, a full one.
  EXPECT_TRUE(Same(Decode(png.EncodeMask(instance, 3, cv::Rect(0, 0, 320, 240))), expected));
  EXPECT_TRUE(Same(Decode(png.EncodeMask(instance, 9, cv::Rect(-1, -1, -1, -1))),
                   cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))));
  const cv::Mat full(240, 320, CV_16UC1, cv::Scalar(2));
  EXPECT_TRUE(Same(Decode(png.EncodeMask(full, 2, cv::Rect(0, 0, 320, 240))),
                   cv::Mat(240, 320, CV_8UC1, cv::Scalar(255))));
  // Runs of every length around the match limits (258) and the 1-2 byte remainders.
  for (int w : {1, 2, 3, 4, 257, 258, 259, 260, 261, 517, 640}) {
    cv::Mat one(3, w, CV_16UC1, cv::Scalar(0));
    one.row(1).setTo(1);
    EXPECT_TRUE(Same(Decode(png.EncodeMask(one, 1, cv::Rect(0, 0, w, 3))), one == 1)) << w;
  }
  EXPECT_LT(png.EncodeMask(instance, 3, rows).size(), 2500u);
}

TEST(PngEncoderTest, RejectsWhatPngCannotHold) {
  EXPECT_THROW(PngEncoder(10), std::invalid_argument);
  PngEncoder png(1);
  EXPECT_THROW(png.Encode(cv::Mat(4, 4, CV_32FC1)), std::invalid_argument);
  EXPECT_THROW(png.EncodeMask(cv::Mat(4, 4, CV_8UC1), 1, cv::Rect()), std::invalid_argument);
}

}  // namespace
}  // namespace scenecheck::gen
