// Image files: PNG with libpng, the rest through the imgcodecs plugin (image_file.h).
#include "scenecheck/sim/image_file.h"

#include <dlfcn.h>
#include <png.h>

#include <csetjmp>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>  // the IMREAD_ / IMWRITE_ flag values only: nothing it links
#include <stdexcept>

#include "imgcodecs_plugin.h"

namespace scenecheck::sim {
namespace {

constexpr std::uint64_t kMaxPixels = 67108864;  // 64 Mpx: no sensor's frame is larger

// ---------------------------------------------------------------------------------------
// PNG through libpng. Its errors longjmp back to the setjmp of the function that called
// it; the frames in between are libpng's and the callbacks below, which own nothing.

struct Reader {
  const unsigned char* data;
  std::size_t n, at;
};

void ReadBytes(png_structp png, png_bytep out, png_size_t len) {
  auto* r = static_cast<Reader*>(png_get_io_ptr(png));
  if (len > r->n - r->at) png_error(png, "file ends early");
  std::memcpy(out, r->data + r->at, len);
  r->at += len;
}

void WriteBytes(png_structp png, png_bytep data, png_size_t len) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + len);
}

void Flush(png_structp) {}

void Fail(png_structp png, png_const_charp message) {
  auto* error = static_cast<std::string*>(png_get_error_ptr(png));
  *error = message;
  std::longjmp(png_jmpbuf(png), 1);
}

void Warn(png_structp, png_const_charp) {}

// The transformations that give `how`'s layout from what the file stores.
void AskLayout(png_structp png, png_infop info, ImageRead how) {
  const int type = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  const bool grey = (type & PNG_COLOR_MASK_COLOR) == 0;
  if (how == ImageRead::kColour) {
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    if (grey) png_set_gray_to_rgb(png);
  } else {
    // Grey with alpha becomes BGRA, as imgcodecs gives it.
    if (grey && (type & PNG_COLOR_MASK_ALPHA)) png_set_gray_to_rgb(png);
    if (depth == 16) png_set_swap(png);  // little-endian samples
  }
  png_set_bgr(png);
  png_set_interlace_handling(png);
}

// The PNG in data[0..n) into *out; "" or libpng's reason.
std::string ReadPng(const unsigned char* data, std::size_t n, ImageRead how, cv::Mat* out) {
  std::string error;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, Fail, Warn);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return "out of memory";
  }
  // What changes after setjmp lives on the heap: a local variable changed between setjmp
  // and longjmp would have no defined value after it.
  struct State {
    Reader reader;
    std::vector<png_bytep> rows;
  };
  const auto state = std::make_unique<State>(State{{data, n, 0}, {}});
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    out->release();
    return error.empty() ? std::string("corrupt PNG") : error;
  }
  png_set_read_fn(png, &state->reader, ReadBytes);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (static_cast<std::uint64_t>(w) * h > kMaxPixels) png_error(png, "more than 64 Mpx");
  AskLayout(png, info, how);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U;
  out->create(static_cast<int>(h), static_cast<int>(w), CV_MAKETYPE(depth, channels));
  std::vector<png_bytep>& rows = state->rows;
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = out->ptr<png_byte>(static_cast<int>(y));
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return {};
}

// The PNG of `image` into *out; "" or libpng's reason.
std::string WritePng(const cv::Mat& image, int level, std::vector<std::uint8_t>* out) {
  static constexpr int kType[] = {0, PNG_COLOR_TYPE_GRAY, 0, PNG_COLOR_TYPE_RGB,
                                  PNG_COLOR_TYPE_RGB_ALPHA};
  std::string error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, Fail, Warn);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return "out of memory";
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return error;
  }
  png_set_write_fn(png, out, WriteBytes, Flush);
  png_set_compression_level(png, level);
  const int bits = image.depth() == CV_16U ? 16 : 8;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols),
               static_cast<png_uint_32>(image.rows), bits, kType[image.channels()],
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (image.channels() >= 3) png_set_bgr(png);
  if (bits == 16) png_set_swap(png);
  for (int y = 0; y < image.rows; ++y) {
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr<png_byte>(y));
  }
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return {};
}

// ---------------------------------------------------------------------------------------
// The imgcodecs plugin, loaded once, at its first use.

struct Plugin {
  ScenecheckDecodeFn decode = nullptr;
  ScenecheckEncodeFn encode = nullptr;
  std::string error;  // why it could not be loaded
};

const Plugin& LoadPlugin() {
  static const Plugin plugin = [] {
    Plugin p;
    // $SCENECHECK_IMGCODECS; else beside an installed command (bin/ and lib/ of one
    // prefix, wherever it was installed); else the build tree's; else the configured
    // prefix's.
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("SCENECHECK_IMGCODECS")) candidates.emplace_back(env);
    std::error_code exe_ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", exe_ec);
    if (!exe_ec) {
      candidates.push_back(
          (exe.parent_path().parent_path() / SCENECHECK_IMGCODECS_RELATIVE).string());
    }
    candidates.emplace_back(SCENECHECK_IMGCODECS_BUILD);
    candidates.emplace_back(SCENECHECK_IMGCODECS_INSTALLED);
    for (const std::string& path : candidates) {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec)) continue;
      void* module = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (module == nullptr) {
        p.error = path + ": " + ::dlerror();
        continue;
      }
      p.decode =
          reinterpret_cast<ScenecheckDecodeFn>(::dlsym(module, "scenecheck_imgcodecs_decode"));
      p.encode =
          reinterpret_cast<ScenecheckEncodeFn>(::dlsym(module, "scenecheck_imgcodecs_encode"));
      if (p.decode != nullptr && p.encode != nullptr) return p;
      p.error = path + ": not the scenecheck imgcodecs plugin";
    }
    if (p.error.empty()) {
      p.error = "the imgcodecs plugin is missing (looked for " + candidates.back() + ")";
    }
    p.decode = nullptr;
    p.encode = nullptr;
    return p;
  }();
  return plugin;
}

const Plugin& RequirePlugin() {
  const Plugin& p = LoadPlugin();
  if (p.decode == nullptr) throw std::runtime_error(p.error);
  return p;
}

bool IsPng(const std::string& bytes) {
  return bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0;
}

}  // namespace

cv::Mat DecodeImage(const std::string& bytes, ImageRead how) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  cv::Mat image;
  if (IsPng(bytes)) {
    const std::string error = ReadPng(data, bytes.size(), how, &image);
    if (!error.empty()) throw std::runtime_error(error);
    return image;
  }
  const Plugin& p = RequirePlugin();
  std::string error;
  const int flags = how == ImageRead::kColour ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED;
  if (!p.decode(data, bytes.size(), flags, &image, &error)) {
    throw std::runtime_error(error.empty() ? std::string("not an image OpenCV decodes") : error);
  }
  return image;
}

std::vector<std::uint8_t> EncodePng(const cv::Mat& image, int level) {
  const int c = image.channels();
  if (image.empty() || (image.depth() != CV_8U && image.depth() != CV_16U) ||
      (c != 1 && c != 3 && c != 4) || level < 0 || level > 9) {
    throw std::invalid_argument(
        "EncodePng: an 8- or 16-bit image of 1, 3 or 4 channels and a "
        "level in 0-9 expected");
  }
  std::vector<std::uint8_t> out;
  const std::string error = WritePng(image, level, &out);
  if (!error.empty()) throw std::runtime_error("cannot encode PNG: " + error);
  return out;
}

std::vector<std::uint8_t> EncodeJpeg(const cv::Mat& image, int quality) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3) ||
      quality < 0 || quality > 100) {
    throw std::invalid_argument(
        "EncodeJpeg: an 8-bit BGR or grey image and a quality in 0-100 "
        "expected");
  }
  const Plugin& p = RequirePlugin();
  std::vector<unsigned char> out;
  std::string error;
  const int params[] = {cv::IMWRITE_JPEG_QUALITY, quality};
  if (!p.encode(".jpg", &image, params, 2, &out, &error)) {
    throw std::runtime_error("cannot encode JPEG: " + error);
  }
  return out;
}

}  // namespace scenecheck::sim
