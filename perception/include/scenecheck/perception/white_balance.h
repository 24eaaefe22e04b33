#pragma once
// The colour of the light a frame was taken under, and the frame as a neutral light shows
// it. A camera sees each surface's albedo times the light's colour, channel by channel, so
// the same blue block is grey-violet under a 3000 K bulb and blue under daylight; the H-S
// histograms of the models, the colour splits of segmentation and the colour names the KB
// keeps all assume a neutral light. The light is estimated from the surfaces that are grey
// under it (walls, laminate, tiles and most of what is not painted): starting from the
// shades-of-grey estimate of the whole frame, the pixels whose chroma is small once it is
// divided out are averaged again, until the estimate settles. Dividing by it is a camera's
// white balance (von Kries: one gain per channel).

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace scenecheck::perception {

struct WhiteBalanceParams {
  bool enabled = true;
  int pixel_stride = 4;             ///< every this many pixels in x and y are read
  double minkowski_p = 6.0;         ///< the first estimate: the p-norm of each channel
  double grey_chroma = 0.10;        ///< (max - min) / max of a pixel taken as grey, balanced
  int iterations = 6;               ///< re-estimates from the grey pixels, at most
  double min_grey_fraction = 0.02;  ///< fewer grey pixels than this share: keep the estimate
  int min_level = 20;               ///< pixels darker (brightest channel) are not read
  int max_level = 250;              ///< pixels with a channel this bright are clipped: not read
  double max_gain = 3.0;            ///< no channel's gain beyond this, nor below its inverse
  /// The estimate's own error (deg between colours seen as directions in rgb): a light
  /// this near neutral is taken as neutral, and a farther one is moved towards neutral by
  /// this much, so that a frame the camera already balanced is left as it is.
  double uncertainty_deg = 4.0;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// The light's colour (r, g, b) as the camera saw it, scaled to unit luminance (0.299 r +
/// 0.587 g + 0.114 b = 1): (1, 1, 1) for a neutral light, for one within the estimate's
/// uncertainty of neutral, and when the frame has too few readable pixels to tell.
Eigen::Vector3d EstimateLight(const cv::Mat& bgr, const WhiteBalanceParams& params);

/// The BGR image divided by the light's colour, channel by channel, saturating at 255.
cv::Mat Balance(const cv::Mat& bgr, const Eigen::Vector3d& light_rgb);
/// The same into *out, whose buffer is reused when it has the image's size and type.
void Balance(const cv::Mat& bgr, const Eigen::Vector3d& light_rgb, cv::Mat* out);

}  // namespace scenecheck::perception
