// The imgcodecs plugin: OpenCV's image decoders and encoders behind two C functions, in a
// shared module of its own so that only a process that needs them loads imgcodecs and
// what it links (image_file.cpp).
#include "imgcodecs_plugin.h"

#include <cstdlib>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

extern "C" {

__attribute__((visibility("default"))) bool scenecheck_imgcodecs_decode(const unsigned char* data,
                                                                        std::size_t n, int flags,
                                                                        cv::Mat* out,
                                                                        std::string* error) {
  // No frame of an RGB-D sensor has 64 Mpx: a header that claims more is refused before
  // the decoder allocates for it (OpenCV reads the limit once, at its first decode).
  static const bool limited = ::setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "67108864", 0) == 0;
  (void)limited;
  try {
    const cv::Mat buf(1, static_cast<int>(n), CV_8UC1, const_cast<unsigned char*>(data));
    *out = n > 0 ? cv::imdecode(buf, flags) : cv::Mat();
  } catch (const cv::Exception& e) {
    *error = e.msg;
    out->release();
  }
  return !out->empty();
}

__attribute__((visibility("default"))) bool scenecheck_imgcodecs_encode(
    const char* ext, const cv::Mat* image, const int* params, int n_params,
    std::vector<unsigned char>* out, std::string* error) {
  try {
    if (cv::imencode(ext, *image, *out, std::vector<int>(params, params + n_params))) return true;
    *error = std::string("cannot encode ") + ext;
  } catch (const cv::Exception& e) {
    *error = e.msg;
  }
  return false;
}
}
