#pragma once
// PNG encoding for datasets, fast enough to keep up with the renderer. OpenCV's encoder
// runs libpng's adaptive filter search on every row (12 ms for a 640x480 colour image
// even uncompressed, 3 ms per mask); this one picks the filter per image kind (none when
// storing, Up otherwise) and zlib's run-length strategy, and encodes instance masks
// straight from the instance image. Output is ordinary PNG that any decoder reads.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace scenecheck::gen {

/// Encodes PNGs into a buffer it reuses. Not thread-safe: one per worker.
class PngEncoder {
 public:
  /// level: zlib level 0 (stored, largest and fastest) to 9. Throws std::invalid_argument
  /// outside 0..9.
  explicit PngEncoder(int level);
  ~PngEncoder();
  PngEncoder(const PngEncoder&) = delete;
  PngEncoder& operator=(const PngEncoder&) = delete;

  /// CV_8UC1 (grey), CV_8UC3 (BGR, written as RGB) or CV_16UC1 (grey, 16 bit). The bytes
  /// stay valid until the next call. Throws std::invalid_argument for another type.
  const std::vector<std::uint8_t>& Encode(const cv::Mat& image);

  /// An 8-bit mask, 255 where instance == id and 0 elsewhere, of a CV_16UC1 instance
  /// image, without building the mask: rows outside `rows_hint` (y, height of a box
  /// holding every pixel of id) are written as zero rows. Whatever the level, masks are
  /// run-length coded (a few hundred bytes to a few KB), in time proportional to the
  /// object's rows.
  const std::vector<std::uint8_t>& EncodeMask(const cv::Mat& instance, std::uint16_t id,
                                              const cv::Rect& rows_hint);

  int level() const { return level_; }

 private:
  struct Stream;
  void Begin(int width, int height, int bit_depth, int colour_type, std::size_t raw_bytes);
  void Row(const std::uint8_t* filtered, std::size_t bytes);
  void End();

  int level_;
  std::unique_ptr<Stream> image_;
  std::vector<std::uint8_t> out_;
  std::vector<std::uint8_t> row_, prev_, filtered_;
};

}  // namespace scenecheck::gen
