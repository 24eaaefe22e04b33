#include "scenecheck/gen/png.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <opencv2/imgproc.hpp>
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

PngEncoder::PngEncoder(int level) : PngEncoder(level, Fast::kOwnHuffman) {}

PngEncoder::PngEncoder(int level, Fast fast)
    : level_(level), own_huffman_(level >= 1 && level <= 5 && fast == Fast::kOwnHuffman) {
  if (level < 0 || level > 9) {
    throw std::invalid_argument("PNG compression level " + std::to_string(level) +
                                ": expected 0 to 9");
  }
  // zlib serves level 0 (stored) and 6-9 (size over speed); 1-5 use HuffmanIdat unless
  // zlib's fast strategies are asked for.
  const bool fast_level = level >= 1 && level <= 5;
  const int strategy = !fast_level || fast == Fast::kOwnHuffman ? Z_DEFAULT_STRATEGY
                       : fast == Fast::kZlibRle                 ? Z_RLE
                                                                : Z_HUFFMAN_ONLY;
  image_ = std::make_unique<Stream>(level, strategy);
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

namespace {

/// Writes bits least significant first into a buffer sized beforehand (the hot loop of
/// the Huffman coder: one shift and an occasional 4-byte store per symbol).
class FastBits {
 public:
  explicit FastBits(std::uint8_t* out) : p_(out) {}
  void Put(std::uint32_t code, int n) {
    acc_ |= static_cast<std::uint64_t>(code) << fill_;
    fill_ += n;
    if (fill_ >= 32) {
      for (int k = 0; k < 4; ++k) p_[k] = static_cast<std::uint8_t>(acc_ >> (8 * k));
      p_ += 4;
      acc_ >>= 32;
      fill_ -= 32;
    }
  }
  /// The literals data[0..n), entry[b] = code | length << 16 for byte b. Three symbols per
  /// flush: codes are at most 15 bits, so three fit on top of the at most 7 bits a flush
  /// leaves, and a flush is one 8-byte store and no branch. Writes up to 8 bytes past the
  /// data's end (the buffer's slack).
  void PutLiterals(const std::uint8_t* data, std::size_t n, const std::uint32_t* entry) {
    while (fill_ >= 8) {
      *p_++ = static_cast<std::uint8_t>(acc_);
      acc_ >>= 8;
      fill_ -= 8;
    }
    std::uint8_t* p = p_;
    std::uint64_t acc = acc_;
    std::uint32_t fill = static_cast<std::uint32_t>(fill_);
    std::size_t k = 0;
    for (; k + 3 <= n; k += 3) {
      for (int j = 0; j < 3; ++j) {
        const std::uint32_t e = entry[data[k + static_cast<std::size_t>(j)]];
        acc |= static_cast<std::uint64_t>(e & 0xffffu) << fill;
        fill += e >> 16;
      }
      std::memcpy(p, &acc, 8);
      p += fill >> 3;
      acc >>= fill & ~7u;
      fill &= 7u;
    }
    p_ = p;
    acc_ = acc;
    fill_ = static_cast<int>(fill);
    for (; k < n; ++k) Put(entry[data[k]] & 0xffffu, static_cast<int>(entry[data[k]] >> 16));
  }
  /// Flushes the last partial byte; returns the end of the data.
  std::uint8_t* Finish() {
    while (fill_ > 0) {
      *p_++ = static_cast<std::uint8_t>(acc_);
      acc_ >>= 8;
      fill_ -= 8;
    }
    fill_ = 0;
    return p_;
  }

 private:
  std::uint8_t* p_;
  std::uint64_t acc_ = 0;
  int fill_ = 0;
};

/// Adler-32 (RFC 1950) of data[0..n), from the initial value 1. In blocks of 4096 bytes, in
/// which the weighted sum sum (L - i) x_i stays under 2^32: plain sums the compiler
/// vectorises, where zlib's adds byte by byte.
__attribute__((target_clones("avx2", "default"))) std::uint32_t Adler32(
    const std::uint8_t* __restrict data, std::size_t n) {
  constexpr std::uint64_t kMod = 65521;
  constexpr std::size_t kBlock = 4096;
  std::uint64_t a = 1, b = 0;
  for (std::size_t at = 0; at < n; at += kBlock) {
    const std::size_t len = std::min(kBlock, n - at);
    const std::uint8_t* x = data + at;
    std::uint32_t s1 = 0, s2 = 0;
    for (std::size_t i = 0; i < len; ++i) {
      s1 += x[i];
      s2 += static_cast<std::uint32_t>(len - i) * x[i];
    }
    b = (b + len * a + s2) % kMod;
    a = (a + s1) % kMod;
  }
  return static_cast<std::uint32_t>(b << 16 | a);
}

/// Huffman code lengths (at most max_bits) for `freq`; symbols of frequency 0 get 0.
/// Deterministic: ties break by symbol. When the tree is too deep the frequencies are
/// halved (keeping every used symbol) and the code rebuilt: slightly suboptimal, simple.
std::vector<int> CodeLengths(std::vector<std::uint64_t> freq, int max_bits) {
  const int n = static_cast<int>(freq.size());
  std::vector<int> used;
  for (int i = 0; i < n; ++i) {
    if (freq[static_cast<std::size_t>(i)] > 0) used.push_back(i);
  }
  // Inflate wants complete codes: give a lone symbol a partner.
  for (int i = 0; used.size() < 2 && i < n; ++i) {
    if (freq[static_cast<std::size_t>(i)] == 0) {
      freq[static_cast<std::size_t>(i)] = 1;
      used.push_back(i);
      std::sort(used.begin(), used.end());
    }
  }
  std::vector<int> lengths(static_cast<std::size_t>(n), 0);
  const std::size_t L = used.size();
  std::vector<std::size_t> leaves(L);
  std::vector<std::uint64_t> weight(2 * L - 1);
  std::vector<std::size_t> parent(2 * L - 1);
  std::vector<int> depth(2 * L - 1);
  for (;;) {
    // Leaves 0..L-1 (in symbol order), internal nodes L.. in the order they are made.
    // Two queues instead of a heap: the leaves sorted by (weight, id), and the internal
    // nodes, made in that order already. Taking the smaller front by (weight, id) is
    // what a min-heap of (weight, id) would pop.
    for (std::size_t k = 0; k < L; ++k) {
      weight[k] = freq[static_cast<std::size_t>(used[k])];
      leaves[k] = k;
    }
    std::sort(leaves.begin(), leaves.end(), [&](std::size_t x, std::size_t y) {
      return weight[x] != weight[y] ? weight[x] < weight[y] : x < y;
    });
    std::size_t next_leaf = 0, next_inner = L, made = L;
    auto take = [&] {
      const bool leaf =
          next_leaf < L && (next_inner == made || weight[leaves[next_leaf]] <= weight[next_inner]);
      return leaf ? leaves[next_leaf++] : next_inner++;
    };
    for (; made < 2 * L - 1; ++made) {
      const std::size_t x = take(), y = take();
      weight[made] = weight[x] + weight[y];
      parent[x] = parent[y] = made;
    }
    // A parent is made after its children: depths from the root down.
    int deepest = 0;
    depth[2 * L - 2] = 0;
    for (std::size_t x = 2 * L - 2; x-- > 0;) {
      depth[x] = depth[parent[x]] + 1;
      if (x < L) {
        lengths[static_cast<std::size_t>(used[x])] = depth[x];
        deepest = std::max(deepest, depth[x]);
      }
    }
    if (deepest <= max_bits) return lengths;
    for (int s : used) {
      auto& f = freq[static_cast<std::size_t>(s)];
      f = (f + 1) / 2;
    }
  }
}

/// Canonical codes (RFC 1951, 3.2.2) for the lengths, bit-reversed for an LSB-first writer.
std::vector<std::uint32_t> CanonicalCodes(const std::vector<int>& lengths) {
  int bl_count[16] = {};
  for (int l : lengths) ++bl_count[l];
  bl_count[0] = 0;
  std::uint32_t next[16] = {};
  std::uint32_t code = 0;
  for (int bits = 1; bits < 16; ++bits) {
    code = (code + static_cast<std::uint32_t>(bl_count[bits - 1])) << 1;
    next[bits] = code;
  }
  std::vector<std::uint32_t> codes(lengths.size(), 0);
  for (std::size_t s = 0; s < lengths.size(); ++s) {
    const int l = lengths[s];
    if (l == 0) continue;
    const std::uint32_t c = next[l]++;
    std::uint32_t reversed = 0;
    for (int i = 0; i < l; ++i) reversed |= ((c >> i) & 1u) << (l - 1 - i);
    codes[s] = reversed;
  }
  return codes;
}

}  // namespace

void PngEncoder::HuffmanIdat(const std::uint8_t* data, std::size_t n) {
  // One dynamic-Huffman deflate block of literals only. Sensor images are noise on smooth
  // surfaces: after the Up filter, string matches are rare and short, and the byte
  // histogram carries nearly all the redundancy (404 KB against zlib's 395 KB on a noisy
  // 640x480 frame) at a fraction of the time.
  //
  // The code is built from the histogram of a quarter of the image, every fourth block of
  // 1 KB (all of a small image), scaled up, with every byte value counted at least once:
  // any byte may occur, so each has a code. On a frame, the quarter's histogram makes a
  // code longer by under 0.1 % than the whole image's.
  constexpr std::size_t kBlock = 1024, kEvery = 4;
  const bool sample = n >= 64 * kBlock;
  std::vector<std::uint64_t> freq(257, 0);
  std::uint64_t counts[4][256] = {};  // four interleaved histograms: no store-to-load stalls
  for (std::size_t at = 0; at < n; at += sample ? kEvery * kBlock : n) {
    const std::size_t end = sample ? std::min(n, at + kBlock) : n;
    std::size_t i = at;
    for (; i + 4 <= end; i += 4) {
      ++counts[0][data[i]];
      ++counts[1][data[i + 1]];
      ++counts[2][data[i + 2]];
      ++counts[3][data[i + 3]];
    }
    for (; i < end; ++i) ++counts[0][data[i]];
  }
  for (int b = 0; b < 256; ++b) {
    const std::uint64_t c = counts[0][b] + counts[1][b] + counts[2][b] + counts[3][b];
    freq[static_cast<std::size_t>(b)] = sample ? kEvery * c + 1 : c;
  }
  freq[256] = 1;  // end of block
  const std::vector<int> lit_len = CodeLengths(freq, 15);
  const std::vector<std::uint32_t> lit_code = CanonicalCodes(lit_len);

  // The code lengths themselves: 257 literal/length lengths and one distance length (a
  // single distance code of one bit, as deflate requires one), each sent as a literal
  // length symbol 0..15 of the code-length code.
  std::vector<int> all(lit_len);
  all.push_back(1);
  std::vector<std::uint64_t> cl_freq(19, 0);
  for (int l : all) ++cl_freq[static_cast<std::size_t>(l)];
  const std::vector<int> cl_len = CodeLengths(cl_freq, 7);
  const std::vector<std::uint32_t> cl_code = CanonicalCodes(cl_len);
  static constexpr int kOrder[19] = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                     11, 4,  12, 3, 13, 2, 14, 1, 15};
  int hclen = 19;
  while (hclen > 4 && cl_len[static_cast<std::size_t>(kOrder[hclen - 1])] == 0) --hclen;

  // Room for the worst case, 15 bits per byte plus the header and the writer's slack, in
  // a buffer kept from image to image (sizing out_ so would zero it every time).
  const std::size_t room = 2 + 64 + (n * 15) / 8 + 16 + 4;
  if (huffman_.size() < room) huffman_.resize(room);
  std::uint8_t* p = huffman_.data();
  *p++ = 0x78;  // zlib: deflate, 32 KB window
  *p++ = 0x01;
  FastBits bits(p);
  bits.Put(1, 1);  // final block
  bits.Put(2, 2);  // dynamic Huffman codes
  bits.Put(0, 5);  // HLIT: 257 literal/length codes
  bits.Put(0, 5);  // HDIST: 1 distance code
  bits.Put(static_cast<std::uint32_t>(hclen - 4), 4);
  for (int k = 0; k < hclen; ++k) {
    bits.Put(static_cast<std::uint32_t>(cl_len[static_cast<std::size_t>(kOrder[k])]), 3);
  }
  for (int l : all) {
    bits.Put(cl_code[static_cast<std::size_t>(l)], cl_len[static_cast<std::size_t>(l)]);
  }
  std::uint32_t entry[256];
  for (int b = 0; b < 256; ++b) {
    const auto s = static_cast<std::size_t>(b);
    entry[b] = lit_code[s] | static_cast<std::uint32_t>(lit_len[s]) << 16;
  }
  bits.PutLiterals(data, n, entry);
  bits.Put(lit_code[256], lit_len[256]);
  p = bits.Finish();
  const std::uint32_t adler = Adler32(data, n);
  for (int k = 3; k >= 0; --k) *p++ = static_cast<std::uint8_t>(adler >> (8 * k));
  out_.insert(out_.end(), huffman_.data(), p);
}

// The filtered image as PNG stores it, into filtered_: a filter byte per row, RGB order,
// 16-bit samples big-endian, Up filter (none when storing: stored data gains nothing
// from it).
void PngEncoder::FilterRows(const cv::Mat& image, std::size_t row_bytes) {
  const int w = image.cols, h = image.rows;
  const bool up = level_ > 0;
  filtered_.resize((row_bytes + 1) * static_cast<std::size_t>(h));
  row_.resize(row_bytes);
  prev_.assign(row_bytes, 0);
  // OpenCV's channel swap is vectorised; a loop over 3-byte pixels is not.
  if (image.type() == CV_8UC3) cv::cvtColor(image, rgb_, cv::COLOR_BGR2RGB);
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* src = image.ptr<std::uint8_t>(v);
    std::uint8_t* raw = row_.data();
    if (image.type() == CV_8UC3) {
      std::memcpy(raw, rgb_.ptr<std::uint8_t>(v), row_bytes);
    } else if (image.type() == CV_16UC1) {
      const auto* s16 = image.ptr<std::uint16_t>(v);
      for (int u = 0; u < w; ++u) {
        raw[2 * u] = static_cast<std::uint8_t>(s16[u] >> 8);
        raw[2 * u + 1] = static_cast<std::uint8_t>(s16[u]);
      }
    } else {
      std::memcpy(raw, src, row_bytes);
    }
    std::uint8_t* f = filtered_.data() + static_cast<std::size_t>(v) * (row_bytes + 1);
    if (up) {
      f[0] = kFilterUp;
      // Restricted local pointers: bytes may alias anything, the vectors' own pointers
      // included, which would keep the compiler from vectorising the row.
      std::uint8_t* __restrict out = f + 1;
      const std::uint8_t* __restrict cur = raw;
      const std::uint8_t* __restrict above = prev_.data();
      for (std::size_t i = 0; i < row_bytes; ++i)
        out[i] = static_cast<std::uint8_t>(cur[i] - above[i]);
      prev_.swap(row_);
    } else {
      f[0] = kFilterNone;
      std::memcpy(f + 1, raw, row_bytes);
    }
  }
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
  const std::size_t raw_bytes = (row_bytes + 1) * static_cast<std::size_t>(h);

  FilterRows(image, row_bytes);

  if (own_huffman_) {
    // Fast levels: our literal-only Huffman block.
    out_.clear();
    out_.insert(out_.end(), kSignature, kSignature + 8);
    std::uint8_t ihdr[13];
    Patch32(ihdr, static_cast<std::uint32_t>(w));
    Patch32(ihdr + 4, static_cast<std::uint32_t>(h));
    ihdr[8] = static_cast<std::uint8_t>(bit_depth);
    ihdr[9] = static_cast<std::uint8_t>(colour_type);
    ihdr[10] = ihdr[11] = ihdr[12] = 0;
    Chunk(&out_, "IHDR", ihdr, sizeof(ihdr));
    const std::size_t idat_at = out_.size();
    Put32(&out_, 0);
    out_.insert(out_.end(), {'I', 'D', 'A', 'T'});
    HuffmanIdat(filtered_.data(), raw_bytes);
    const std::size_t data = out_.size() - idat_at - 8;
    Patch32(out_.data() + idat_at, static_cast<std::uint32_t>(data));
    Put32(&out_, static_cast<std::uint32_t>(
                     crc32(0L, out_.data() + idat_at + 4, static_cast<uInt>(data + 4))));
    Chunk(&out_, "IEND", nullptr, 0);
    return out_;
  }
  // Stored (0), the thorough levels (6-9) and zlib's fast strategies: zlib.
  Begin(w, h, bit_depth, colour_type, raw_bytes);
  Row(filtered_.data(), raw_bytes);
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
