#pragma once
// The simulated RGB-D sensor's model: presets (sim/cameras.yaml), and the depth and colour
// effects of a Kinect-v1-class structured-light camera such as the paper's Asus Xtion Pro
// Live. Each effect is a named switch with its constants; every random draw is a function
// of (scene seed, frame index, purpose) (the depth noise: a hash of that seed and the
// pixel's index; the colour noise: a stream seeded by it), so a frame's noise does not
// depend on what was rendered before it.

#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "scenecheck/perception/camera.h"
#include "scenecheck/sim/random.h"

namespace scenecheck::sim {

/// Depth effects of a structured-light sensor. YAML: the switches under `noise:`, the
/// constants under `depth:` (same names).
struct DepthNoiseParams {
  // Switches.
  bool range = true;         ///< no reading outside [K.min_range_m, K.max_range_m]
  bool quantisation = true;  ///< depth from a disparity quantised to disparity_step_px
  bool axial = true;         ///< Gaussian noise along the ray (Nguyen et al. 2012)
  bool lateral = true;       ///< each reading taken from a jittered pixel
  bool silhouettes = true;   ///< no reading on either side of a depth discontinuity
  bool shadow = true;        ///< no reading where the projector's pattern is occluded
  bool grazing = true;       ///< no reading where the ray meets the surface too obliquely

  // Constants.
  double baseline_m = 0.075;          ///< projector to IR camera, along +x of the camera
  double disparity_focal_px = 580.0;  ///< focal length of the IR camera (disparity model)
  double disparity_step_px = 0.125;   ///< disparity resolution: step at z = z^2 s / (b f)
  /// Total spread sigma_z(z) = a + b (z - z0)^2 (m) of a reading, as Nguyen et al.
  /// measured it on the quantised output: with quantisation on, the Gaussian part is
  /// narrowed so that Gaussian and quantisation error together have sigma_z.
  double axial_sigma_a_m = 0.0012;
  double axial_sigma_b_per_m = 0.0019;
  double axial_sigma_z0_m = 0.4;
  double lateral_sigma_px = 0.8;    ///< standard deviation of the pixel jitter, per axis
  double edge_disparity_px = 0.5;   ///< a jump this large between 4-neighbours is an edge
  double max_incidence_deg = 80.0;  ///< angle between ray and surface normal, at most

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Colour effects: per-pixel, per-channel Gaussian noise of a sensor with read noise and
/// shot noise, sigma(I) = sqrt(read_sigma^2 + shot_gain * I) in grey levels (I in 0..255).
/// Zero-mean, so an object's mean hue and saturation stay put while its value follows
/// the light (the paper drops V for this reason).
struct ColourNoiseParams {
  bool noise = true;        ///< switch (YAML `noise: {colour: ...}`)
  double read_sigma = 1.5;  ///< grey levels
  double shot_gain = 0.02;  ///< grey levels^2 per grey level

  void Validate() const;
};

/// A camera preset: what the sensor is, before any scene override.
struct SensorModel {
  std::string name;
  perception::CameraIntrinsics K;
  double rate_hz = 30.0;  ///< frames per second
  DepthNoiseParams depth;
  ColourNoiseParams colour;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// The camera presets of a YAML file (sim/cameras.yaml). Immutable after loading.
class SensorPresets {
 public:
  /// Reads the presets; throws std::runtime_error "<file>:<line>: <what was expected>".
  static SensorPresets Load(const std::string& path);
  /// $SCENECHECK_CAMERAS, else <source dir>/sim/cameras.yaml.
  static std::string DefaultPath();

  bool Has(const std::string& name) const { return presets_.count(name) > 0; }
  /// Throws std::invalid_argument naming the file and the known presets when unknown.
  const SensorModel& Get(const std::string& name) const;
  std::vector<std::string> Names() const;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::map<std::string, SensorModel> presets_;
};

/// The named preset of the default presets file (SensorPresets::DefaultPath()).
/// Throws std::invalid_argument naming the preset and the file when it is unknown.
SensorModel SensorPreset(const std::string& name);

/// The depth half of the sensor: turns the renderer's exact depth into the reading of a
/// structured-light sensor. Tables are built once; Apply allocates nothing once its
/// scratch and `out` have the image's size. Not thread-safe (one per camera).
class DepthSensor {
 public:
  DepthSensor(const perception::CameraIntrinsics& K, const DepthNoiseParams& params);

  /// exact: CV_32FC1 metres along the optical axis, 0 where nothing was hit, K's size.
  /// out: the reading (CV_32FC1 m, 0 = no reading); must not share exact's pixels.
  /// seed: SeedFor(scene seed, frame index, RandomPurpose::kDepthNoise); pixel i draws
  /// Hash32(key + i), key the seed's two halves xor-ed (sim/src/sensor_rows.h).
  /// Throws std::invalid_argument for a wrong type or size.
  void Apply(const cv::Mat& exact, std::uint64_t seed, cv::Mat* out);

  /// Disparity (px) of depth z (m): b f / z.
  double Disparity(double z_m) const { return bf_ / z_m; }
  /// The quantisation level nearest to z (m): b f / (s round(b f / (s z))).
  double Quantised(double z_m) const;
  /// Spacing (m) of the quantisation levels near z: z^2 s / (b f).
  double QuantisationStep(double z_m) const { return z_m * z_m * params_.disparity_step_px / bf_; }
  /// Total spread of a reading at z (m): the model's sigma_z.
  double AxialSigma(double z_m) const;

  const DepthNoiseParams& params() const { return params_; }

 private:
  double GaussianSigma(double z_m) const;  // the Gaussian part (see axial_sigma_a_m)
  // The readable disparity (steps), padded, into source_.
  void MarkValid(const cv::Mat& exact);

  perception::CameraIntrinsics K_;
  DepthNoiseParams params_;
  double bf_;                          // baseline * focal (m px)
  double levels_;                      // b f / s: disparity in steps = levels_ / z
  NormalTable normal_;                 // rows::kNormalBits (12): stays in L1 cache
  std::vector<std::int32_t> jitter_;   // 2^rows::kJitterBits offsets into the padded source
  int pad_ = 0;                        // largest jitter (px); 0 without lateral jitter
  int max_level_ = 0;                  // disparity level of the nearest depth (kMinDepthM)
  std::vector<float> sigma_steps_;     // Gaussian sigma in disparity steps, per 1/4 step
  std::vector<float> ray_x_, ray_y_;   // (u - cx) / fx, (v - cy) / fy
  std::vector<std::uint32_t> draws_;   // row scratch: the pixels' random bits
  std::vector<float> read_, noise_;    // row scratch: disparity read, axial noise (steps)
  cv::Mat disparity_;                  // scratch, CV_32FC1, px
  cv::Mat source_;                     // scratch, CV_32FC1 padded by pad_: readable disparity
                                       // in steps, 0 where there is no reading
};

/// The colour half of the sensor: per-pixel noise on the rendered (Lambert-shaded) image.
class ColourSensor {
 public:
  explicit ColourSensor(const ColourNoiseParams& params);
  /// Adds noise in place to a CV_8UC3 image; seed: SeedFor(scene, frame, kColourNoise).
  /// Each byte draws its own 10 bits, a hash of the seed and the byte's place: its noise
  /// depends on its value and place only, not on the rest of the image.
  void Apply(std::uint64_t seed, cv::Mat* bgr) const;
  /// Noise sigma (grey levels) at grey level 0..255.
  double Sigma(int level) const { return sigma_[static_cast<std::size_t>(level)]; }

 private:
  ColourNoiseParams params_;
  std::vector<float> sigma_;  // per grey level
  /// noisy_[I << 10 | k]: grey level I plus sigma(I) times the k-th of 1024 normal
  /// quantiles, rounded and clamped. One lookup per channel; the rows of the levels an
  /// image holds stay in cache.
  std::vector<std::uint8_t> noisy_;
};

}  // namespace scenecheck::sim
