#pragma once
// The interface of the imgcodecs plugin (imgcodecs_plugin.cpp), which image_file.cpp
// loads with dlopen at the first image that is not a PNG. C linkage, so that the loader
// finds the functions by name; the types are the project's own build's.

#include <cstddef>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

extern "C" {

/// cv::imdecode of data[0..n) with `flags`; false and the reason in *error when it fails.
using ScenecheckDecodeFn = bool (*)(const unsigned char* data, std::size_t n, int flags,
                                    cv::Mat* out, std::string* error);
/// cv::imencode of *image as `ext` (".jpg", ...) with params[0..n_params).
using ScenecheckEncodeFn = bool (*)(const char* ext, const cv::Mat* image, const int* params,
                                    int n_params, std::vector<unsigned char>* out,
                                    std::string* error);

bool scenecheck_imgcodecs_decode(const unsigned char* data, std::size_t n, int flags, cv::Mat* out,
                                 std::string* error);
bool scenecheck_imgcodecs_encode(const char* ext, const cv::Mat* image, const int* params,
                                 int n_params, std::vector<unsigned char>* out, std::string* error);
}
