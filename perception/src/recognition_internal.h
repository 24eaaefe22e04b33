#pragma once
// Internals of recognition shared by its translation units: the canonical resampling of
// an image region, and the box of an object of known size fitted to its visible points.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/recognition.h"
#include "scenecheck/perception/segmentation.h"

namespace scenecheck::perception::internal {

/// A region of a source image resampled to canonical scale: canonical pixel (x, y) shows
/// source pixel (ox + x / scale, oy + y / scale); canonical depth = source depth - shift.
struct CanonicalMap {
  double scale = 1.0;
  double ox = 0.0;
  double oy = 0.0;
  double depth_shift_m = 0.0;
  cv::Size size;

  /// The 2x3 affine source -> canonical for cv::warpAffine.
  cv::Mat Affine() const;
  cv::Point2d ToSource(double x, double y) const { return {ox + x / scale, oy + y / scale}; }
  /// A canonical rectangle in source pixels (rounded outwards).
  cv::Rect RectToSource(const cv::Rect& r) const;
};

/// The resampled images of one region. Buffers are reused by the next Resample.
struct CanonicalImages {
  cv::Mat bgr;       ///< CV_8UC3
  cv::Mat depth_m;   ///< CV_32FC1, shifted depth, 0 = no reading
  cv::Mat depth_mm;  ///< CV_16UC1, what LINE-MOD's depth modality reads
  cv::Mat bins;      ///< CV_16UC1, H-S histogram bin of every pixel
  cv::Mat scratch;   ///< CV_32FC1 warp target before the shift
  cv::Mat hsv;       ///< CV_8UC3
};

/// Resamples bgr (CV_8UC3) and depth (CV_32FC1 m) by map. Pixels outside the source get
/// replicated colour and no depth.
void Resample(const cv::Mat& bgr, const cv::Mat& depth, const CanonicalMap& map,
              const TemplateParams& params, CanonicalImages* out);

/// The H-S bin index of every pixel (see TemplateParams): CV_16UC1.
void HistogramBins(const cv::Mat& bgr, const TemplateParams& params, cv::Mat* hsv, cv::Mat* bins);

/// Spreads each bin of an H-S histogram over its neighbours (1/4, 1/2, 1/4 along hue,
/// circularly, then along saturation): hue wraps (a red object's pixels fall on both ends
/// of the hue axis), and the slight shifts of hue and saturation under other light then
/// move mass between overlapping bins rather than between disjoint ones.
cv::Mat SmoothHue(const cv::Mat& hist);

/// How many bins a histogram has.
inline int NumBins(const TemplateParams& p) { return p.hue_bins * p.saturation_bins; }

/// Scratch for FitKnownBox: no allocation per match once warmed up.
struct BoxFitScratch {
  std::vector<float> a, b, z;
  std::vector<float> a_low, a_high, b_low, b_high;  // FitKnownBox's bounded heaps
  std::vector<float> x, y;                          // FitKnownBox's points in a decorrelated order
};

/// The box of an upright object of known size (x, y in its own frame, z) centred at
/// centre_W, from the world points of its visible surface: yaw0_rad is the yaw the
/// template's view implies, refined within params.yaw_search_rad by the smallest
/// footprint of the points unless the shape is a body of revolution (symmetric: yaw 0).
/// inside_fraction: the share of the points inside the box inflated by box_inflate_m.
OrientedBox FitKnownBox(const std::vector<Eigen::Vector3f>& p_W, const Eigen::Vector3d& centre_W,
                        const Eigen::Vector3d& size_m, double yaw0_rad, bool symmetric,
                        const MatchParams& params, BoxFitScratch* scratch,
                        double* inside_fraction);

/// How much taller the box is than the room between what it stands on and the highest
/// of the points (its third highest, past a spike or two of noise). It stands on the
/// highest plane whose seen hull holds the box's centre and that lies under the points'
/// lowest percentile by at most min_height_m, or on foot_z when that is higher: the top
/// of the object that segmentation saw the matched segment stand on (a box on another
/// object stands on that object's top, not on the plane under both, whatever else of the
/// other object the template's mask takes in). Negative when there is room to spare; minus
/// infinity when nothing is under the box or there are no points. heights: scratch.
double HeightExcess(const std::vector<Eigen::Vector3f>& p_W, const OrientedBox& box,
                    const std::vector<SupportPlane>& planes, float min_height_m, double foot_z,
                    std::vector<float>* heights);

/// The rotation that turns the optical axis (0, 0, 1) onto the unit vector ray_C by the
/// smallest angle: a template seen on the axis, moved to where the object is in the image.
Eigen::Matrix3d AxisToRay(const Eigen::Vector3d& ray_C);

/// Overlap of two rectangles: intersection area / smaller area, in [0, 1].
double OverlapOfSmaller(const cv::Rect& a, const cv::Rect& b);

}  // namespace scenecheck::perception::internal
