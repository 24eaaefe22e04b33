#pragma once
// PNG encoding for datasets, fast enough to keep up with the renderer. OpenCV's encoder
// runs libpng's adaptive filter search on every row (12 ms for a 640x480 colour image
// even uncompressed, 3 ms per mask) and zlib's match search (another 10 ms on a noisy
// frame, which has few matches to find). This one uses the Up filter and, at levels 1-5,
// a literal-only Huffman block (same size within 3 %, several times faster); zlib for
// level 0 (stored) and 6-9; and encodes instance masks straight from the instance image
// as runs. Output is ordinary PNG that any decoder reads.

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

namespace scenecheck::gen {

/// Encodes PNGs into a buffer it reuses. Not thread-safe: one per worker.
class PngEncoder {
 public:
  /// level: 0 stored (largest, fastest); 1-5 Huffman-coded (about 2.3x smaller); 6-9
  /// zlib's full search (a few % smaller again, several times slower). Throws
  /// std::invalid_argument outside 0..9.
  explicit PngEncoder(int level);
  /// What deflates at levels 1-5: the project's literal-only Huffman block (the default),
  /// or zlib with its Z_HUFFMAN_ONLY or Z_RLE strategy (for the benchmark that compares
  /// them; see README).
  enum class Fast { kOwnHuffman, kZlibHuffmanOnly, kZlibRle };
  PngEncoder(int level, Fast fast);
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
  void HuffmanIdat(const std::uint8_t* data, std::size_t n);     // appends the zlib stream
  void FilterRows(const cv::Mat& image, std::size_t row_bytes);  // into filtered_

  int level_;
  bool own_huffman_;  ///< levels 1-5 with Fast::kOwnHuffman
  std::unique_ptr<Stream> image_;
  std::vector<std::uint8_t> out_;
  std::vector<std::uint8_t> row_, prev_, filtered_;
  cv::Mat rgb_;                        // a colour image in PNG's channel order
  std::vector<std::uint8_t> huffman_;  // HuffmanIdat's output before it joins out_
};

}  // namespace scenecheck::gen
