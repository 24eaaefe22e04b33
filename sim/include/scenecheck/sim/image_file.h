#pragma once
// Image files. PNG is read and written here, with libpng. Every other format OpenCV
// reads (JPEG, TIFF, ...) goes through OpenCV's imgcodecs, which lives in a plugin loaded
// at the first such image: imgcodecs brings 139 shared libraries (GDAL, GDCM, codecs),
// 0.1 s of every process's start, and most runs read and write PNG only
// (docs/architecture.md, "Image files").

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

namespace scenecheck::sim {

/// How an image is decoded, as OpenCV's IMREAD_UNCHANGED and IMREAD_COLOR do: as stored
/// (8 or 16 bits; 1, 3 or 4 channels, colour in BGR order; a palette expanded), or as
/// 8-bit BGR (grey replicated, alpha dropped, 16 bits shifted down to 8).
enum class ImageRead { kUnchanged, kColour };

/// The image in `bytes` (a PNG by its signature; anything else through imgcodecs).
/// Throws std::runtime_error(reason) when it cannot be decoded, or has more than 64 Mpx.
cv::Mat DecodeImage(const std::string& bytes, ImageRead how);

/// A PNG of an 8- or 16-bit image of 1, 3 or 4 channels (BGR order), at zlib `level`
/// (0-9). Throws std::invalid_argument for any other image.
std::vector<std::uint8_t> EncodePng(const cv::Mat& image, int level);

/// A JPEG of an 8-bit BGR or grey image at `quality` (0-100), through imgcodecs.
std::vector<std::uint8_t> EncodeJpeg(const cv::Mat& image, int quality);

}  // namespace scenecheck::sim
