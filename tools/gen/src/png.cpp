#include "scenecheck/gen/png.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace scenecheck::gen {
namespace {

constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr std::uint8_t kFilterNone = 0;
constexpr std::uint8_t kFilterUp = 2;
constexpr int kGrey = 0;
constexpr int kRgb = 2;

void Put32(std::vector<std::uint8_t>* out, std::uint32_t v) {
  out->push_back(static_cast<std::uint8_t>(v >> 24));
  out->push_back(static_cast<std::uint8_t>(v >> 16));
  out->push_back(static_cast<std::uint8_t>(v >> 8));
  out->push_back(static_cast<std::uint8_t>(v));
}

void Patch32(std::uint8_t* at, std::uint32_t v) {
  at[0] = static_cast<std::uint8_t>(v >> 24);
  at[1] = static_cast<std::uint8_t>(v >> 16);
  at[2] = static_cast<std::uint8_t>(v >> 8);
  at[3] = static_cast<std::uint8_t>(v);
}

/// Appends a whole chunk (length, type, data, CRC over type and data).
void Chunk(std::vector<std::uint8_t>* out, const char type[4], const std::uint8_t* data,
           std::size_t n) {
  Put32(out, static_cast<std::uint32_t>(n));
  const std::size_t at = out->size();
  out->insert(out->end(), type, type + 4);
  out->insert(out->end(), data, data + n);
  Put32(out, static_cast<std::uint32_t>(crc32(0L, out->data() + at, static_cast<uInt>(n + 4))));
}

}  // namespace

/// One zlib deflate state, reset between images (its ~270 KB is allocated once).
struct PngEncoder::Stream {
  z_stream z{};
  std::size_t idat_at = 0;  // offset of the IDAT chunk's length field in out_

  Stream(int level, int strategy) {
    if (deflateInit2(&z, level, Z_DEFLATED, 15, 8, strategy) != Z_OK) {
      throw std::runtime_error("PNG encoder: zlib initialisation failed");
    }
  }
  ~Stream() { deflateEnd(&z); }
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
};

PngEncoder::PngEncoder(int level) : level_(level) {
  if (level < 0 || level > 9) {
    throw std::invalid_argument("PNG compression level " + std::to_string(level) +
                                ": expected 0 to 9");
  }
  // Sensor images are noisy: long matches are rare, so run-length matching compresses
  // nearly as well as the default strategy at a fraction of the time. Level 6 and up ask
  // for size over speed.
  image_ = std::make_unique<Stream>(level, level >= 6 ? Z_DEFAULT_STRATEGY : Z_RLE);
}

PngEncoder::~PngEncoder() = default;

void PngEncoder::Begin(int width, int height, int bit_depth, int colour_type,
                       std::size_t raw_bytes) {
  out_.clear();
  out_.insert(out_.end(), kSignature, kSignature + 8);
  std::uint8_t ihdr[13];
  Patch32(ihdr, static_cast<std::uint32_t>(width));
  Patch32(ihdr + 4, static_cast<std::uint32_t>(height));
  ihdr[8] = static_cast<std::uint8_t>(bit_depth);
  ihdr[9] = static_cast<std::uint8_t>(colour_type);
  ihdr[10] = 0;  // deflate
  ihdr[11] = 0;  // adaptive filtering (one filter type byte per row)
  ihdr[12] = 0;  // no interlace
  Chunk(&out_, "IHDR", ihdr, sizeof(ihdr));

  Stream& s = *image_;
  deflateReset(&s.z);
  s.idat_at = out_.size();
  // Room for the whole compressed stream: deflate never needs to stop for output.
  const std::size_t bound = deflateBound(&s.z, static_cast<uLong>(raw_bytes));
  out_.resize(s.idat_at + 8 + bound + 12 + 16);
  std::memcpy(out_.data() + s.idat_at + 4, "IDAT", 4);
  s.z.next_out = out_.data() + s.idat_at + 8;
  s.z.avail_out = static_cast<uInt>(bound);
}

void PngEncoder::Row(const std::uint8_t* filtered, std::size_t bytes) {
  Stream& s = *image_;
  s.z.next_in = const_cast<Bytef*>(filtered);
  s.z.avail_in = static_cast<uInt>(bytes);
  if (deflate(&s.z, Z_NO_FLUSH) != Z_OK || s.z.avail_in != 0) {
    throw std::runtime_error("PNG encoder: deflate failed");
  }
}

void PngEncoder::End() {
  Stream& s = *image_;
  s.z.next_in = nullptr;
  s.z.avail_in = 0;
  if (deflate(&s.z, Z_FINISH) != Z_STREAM_END) {
    throw std::runtime_error("PNG encoder: deflate did not finish");
  }
  const std::size_t data = s.z.total_out;
  Patch32(out_.data() + s.idat_at, static_cast<std::uint32_t>(data));
  const std::size_t crc_at = s.idat_at + 8 + data;
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, out_.data() + s.idat_at + 4, static_cast<uInt>(data + 4)));
  out_.resize(crc_at);
  Put32(&out_, crc);
  Chunk(&out_, "IEND", nullptr, 0);
}

const std::vector<std::uint8_t>& PngEncoder::Encode(const cv::Mat& image) {
  int bit_depth = 8, colour_type = kGrey;
  std::size_t bytes_per_pixel = 1;
  switch (image.type()) {
    case CV_8UC1:
      break;
    case CV_8UC3:
      colour_type = kRgb;
      bytes_per_pixel = 3;
      break;
    case CV_16UC1:
      bit_depth = 16;
      bytes_per_pixel = 2;
      break;
    default:
      throw std::invalid_argument("PNG encoder: expected CV_8UC1, CV_8UC3 or CV_16UC1 image");
  }
  const int w = image.cols, h = image.rows;
  const std::size_t row_bytes = bytes_per_pixel * static_cast<std::size_t>(w);
  Begin(w, h, bit_depth, colour_type, (row_bytes + 1) * static_cast<std::size_t>(h));
  const bool up = level_ > 0;  // stored data gains nothing from filtering
  row_.resize(row_bytes);
  prev_.assign(row_bytes, 0);
  filtered_.resize(row_bytes + 1);
  for (int v = 0; v < h; ++v) {
    // The row as PNG stores it: RGB order, 16-bit samples big-endian.
    const std::uint8_t* src = image.ptr<std::uint8_t>(v);
    std::uint8_t* raw = row_.data();
    if (image.type() == CV_8UC3) {
      for (int u = 0; u < w; ++u) {
        raw[3 * u] = src[3 * u + 2];
        raw[3 * u + 1] = src[3 * u + 1];
        raw[3 * u + 2] = src[3 * u];
      }
    } else if (image.type() == CV_16UC1) {
      const auto* s16 = image.ptr<std::uint16_t>(v);
      for (int u = 0; u < w; ++u) {
        raw[2 * u] = static_cast<std::uint8_t>(s16[u] >> 8);
        raw[2 * u + 1] = static_cast<std::uint8_t>(s16[u]);
      }
    } else {
      std::memcpy(raw, src, row_bytes);
    }
    std::uint8_t* f = filtered_.data();
    if (up) {
      f[0] = kFilterUp;
      for (std::size_t i = 0; i < row_bytes; ++i) {
        f[i + 1] = static_cast<std::uint8_t>(raw[i] - prev_[i]);
      }
      prev_.swap(row_);
    } else {
      f[0] = kFilterNone;
      std::memcpy(f + 1, raw, row_bytes);
    }
    Row(f, row_bytes + 1);
  }
  End();
  return out_;
}

namespace {

/// Appends bits least significant first, as deflate packs them.
class BitWriter {
 public:
  explicit BitWriter(std::vector<std::uint8_t>* out) : out_(out) {}
  void Bits(std::uint32_t value, int n) {
    acc_ |= static_cast<std::uint64_t>(value) << fill_;
    fill_ += n;
    while (fill_ >= 8) {
      out_->push_back(static_cast<std::uint8_t>(acc_));
      acc_ >>= 8;
      fill_ -= 8;
    }
  }
  /// A Huffman code: most significant bit first.
  void Code(std::uint32_t code, int n) {
    std::uint32_t reversed = 0;
    for (int i = 0; i < n; ++i) reversed |= ((code >> i) & 1u) << (n - 1 - i);
    Bits(reversed, n);
  }
  void Flush() {
    if (fill_ > 0) out_->push_back(static_cast<std::uint8_t>(acc_));
    acc_ = 0;
    fill_ = 0;
  }

 private:
  std::vector<std::uint8_t>* out_;
  std::uint64_t acc_ = 0;
  int fill_ = 0;
};

/// Deflate's fixed literal/length code (RFC 1951, 3.2.6).
void FixedLiteral(BitWriter& w, int v) {
  if (v < 144)
    w.Code(0x30 + v, 8);
  else if (v < 256)
    w.Code(0x190 + (v - 144), 9);
  else if (v < 280)
    w.Code(v - 256, 7);
  else
    w.Code(0xc0 + (v - 280), 8);
}

/// A match of `length` (3..258) at distance 1: length code, extra bits, distance code 0.
void RepeatLast(BitWriter& w, int length) {
  static constexpr int kBase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                    31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
  static constexpr int kExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                     2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
  int c = 28;
  while (kBase[c] > length) --c;
  FixedLiteral(w, 257 + c);
  if (kExtra[c] > 0) w.Bits(static_cast<std::uint32_t>(length - kBase[c]), kExtra[c]);
  w.Code(0, 5);  // distance code 0: distance 1
}

/// Adler-32 of `n` copies of `byte`, continued from (a, b) (RFC 1950), in closed form.
void AdlerRun(std::uint64_t* a, std::uint64_t* b, std::uint8_t byte, std::uint64_t n) {
  constexpr std::uint64_t kMod = 65521;
  const std::uint64_t c = byte;
  // b gains a for each byte plus the running sum of the run: n a + c n (n + 1) / 2.
  *b = (*b + (n % kMod) * *a + c * ((n * (n + 1) / 2) % kMod)) % kMod;
  *a = (*a + c * (n % kMod)) % kMod;
}

}  // namespace

const std::vector<std::uint8_t>& PngEncoder::EncodeMask(const cv::Mat& instance, std::uint16_t id,
                                                        const cv::Rect& rows_hint) {
  if (instance.type() != CV_16UC1) {
    throw std::invalid_argument("PNG encoder: instance image must be CV_16UC1");
  }
  // A mask is a few long runs of 0 and 255: one fixed-Huffman deflate block of a literal
  // and distance-1 matches per run costs a pass over the object's rows only, where zlib
  // would scan every byte of the image.
  const int w = instance.cols, h = instance.rows;
  out_.clear();
  out_.insert(out_.end(), kSignature, kSignature + 8);
  std::uint8_t ihdr[13];
  Patch32(ihdr, static_cast<std::uint32_t>(w));
  Patch32(ihdr + 4, static_cast<std::uint32_t>(h));
  ihdr[8] = 8;
  ihdr[9] = kGrey;
  ihdr[10] = ihdr[11] = ihdr[12] = 0;
  Chunk(&out_, "IHDR", ihdr, sizeof(ihdr));
  const std::size_t idat_at = out_.size();
  Put32(&out_, 0);  // length, patched below
  out_.insert(out_.end(), {'I', 'D', 'A', 'T'});
  out_.push_back(0x78);  // zlib: deflate, 32 KB window
  out_.push_back(0x01);  // no dictionary, check bits
  BitWriter bits(&out_);
  bits.Bits(1, 1);  // final block
  bits.Bits(1, 2);  // fixed Huffman codes
  std::uint64_t adler_a = 1, adler_b = 0;
  int run_byte = -1;
  std::uint64_t run = 0;
  auto flush_run = [&] {
    if (run == 0) return;
    AdlerRun(&adler_a, &adler_b, static_cast<std::uint8_t>(run_byte), run);
    FixedLiteral(bits, run_byte);
    std::uint64_t left = run - 1;
    while (left >= 3) {
      // Never leave 1 or 2 behind a maximal match: they would need literals.
      int len = static_cast<int>(std::min<std::uint64_t>(left, 258));
      if (left - len > 0 && left - len < 3) len -= 3;
      RepeatLast(bits, len);
      left -= static_cast<std::uint64_t>(len);
    }
    for (; left > 0; --left) FixedLiteral(bits, run_byte);
    run = 0;
  };
  auto put = [&](std::uint8_t byte, std::uint64_t n) {
    if (static_cast<int>(byte) != run_byte) {
      flush_run();
      run_byte = byte;
    }
    run += n;
  };
  const int v0 = std::max(0, rows_hint.y), v1 = std::min(h, rows_hint.y + rows_hint.height);
  // Rows before the object: filter byte 0 and w zeros each, one run.
  if (v0 > 0) put(0, static_cast<std::uint64_t>(v0) * (w + 1));
  for (int v = v0; v < v1; ++v) {
    const auto* ids = instance.ptr<std::uint16_t>(v);
    put(0, 1);  // filter: none
    for (int u = 0; u < w;) {
      const bool on = ids[u] == id;
      int end = u + 1;
      while (end < w && (ids[end] == id) == on) ++end;
      put(on ? 255 : 0, static_cast<std::uint64_t>(end - u));
      u = end;
    }
  }
  if (std::max(v0, v1) < h) put(0, static_cast<std::uint64_t>(h - std::max(v0, v1)) * (w + 1));
  flush_run();
  FixedLiteral(bits, 256);  // end of block
  bits.Flush();
  const auto adler = static_cast<std::uint32_t>((adler_b << 16) | adler_a);
  Put32(&out_, adler);
  const std::size_t data = out_.size() - idat_at - 8;
  Patch32(out_.data() + idat_at, static_cast<std::uint32_t>(data));
  const auto crc =
      static_cast<std::uint32_t>(crc32(0L, out_.data() + idat_at + 4, static_cast<uInt>(data + 4)));
  Put32(&out_, crc);
  Chunk(&out_, "IEND", nullptr, 0);
  return out_;
}

}  // namespace scenecheck::gen
