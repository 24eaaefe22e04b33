#pragma once
// `scenecheck eval realism DIR`: how much simulated frames look like real recordings of
// the same kind. DIR holds labelled recordings in the mOSD layout (organised PCD, labels
// 1-9 the support, 10k+j part j of object k). The simulator draws scenes of the same
// kind (boxes apart and touching, printed; stacked boxes; objects behind objects;
// cylinders; on a textured table), seen from the camera height and pitch fitted to the
// recordings, labels them in the same scheme and crops them as mOSD is cropped (the table
// top and what stands on it). Both sides then go through the same code: simple image
// statistics (valid depth, depth noise against distance, hue of object and table points)
// and perception's segmentation scored per labelled part (eval_segmentation.h).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/harness/eval_segmentation.h"
#include "scenecheck/harness/pcd.h"

namespace scenecheck::sim {
class RgbdCamera;
}  // namespace scenecheck::sim

namespace scenecheck::harness {

using Rgb = std::array<std::uint8_t, 3>;

struct RealismOptions {
  std::string real_path;              ///< labelled PCD file or folder (eval segmentation's input)
  int sim_scenes = 45;                ///< simulated scenes (the learn set's groups in turn)
  std::uint64_t seed = 1;             ///< of the simulated scenes
  std::string sensor = "kinect_v1";   ///< camera preset of the simulated frames
  bool merge_parts = false;           ///< score objects rather than their parts
  std::vector<std::string> settings;  ///< stack parameters, "group.name=value"
  /// When set: the simulated clouds as DIR/sim_<i>.pcd (labelled, cropped), so that
  /// `eval segmentation DIR` and any other tool can read them.
  std::string out_dir;
};

/// Depth-noise bins (m) of the statistics: [0.5, 0.75), [0.75, 1), [1, 1.25), [1.25, 1.5),
/// [1.5, 2).
constexpr std::array<double, 6> kNoiseBinEdgesM = {0.5, 0.75, 1.0, 1.25, 1.5, 2.0};
/// Hue bins: twelve of 30 degrees (red first) for coloured points, then one for grey
/// (saturation under 0.2 or value under 0.15).
constexpr int kHueBins = 13;

/// Statistics of a set of clouds.
struct CloudStats {
  long long points = 0;  ///< grid points
  long long valid = 0;   ///< with a reading
  /// Per noise bin: the RMS distance (m) of the points of each 8 x 8 patch of the
  /// support to the patch's own plane, binned by the patch's mean depth.
  std::array<std::vector<double>, kNoiseBinEdgesM.size() - 1> patch_rms_m;
  std::array<long long, kHueBins> object_hue{};   ///< points labelled as objects
  std::array<long long, kHueBins> support_hue{};  ///< points labelled as the support

  void Add(const PcdCloud& cloud);
  double ValidShare() const { return points > 0 ? static_cast<double>(valid) / points : 0.0; }
  /// Median patch RMS of a bin (m); 0 when the bin has no patch.
  double NoiseM(std::size_t bin) const;
};

/// Shares of a histogram (summing to 1; zeros when it is empty).
std::array<double, kHueBins> Shares(const std::array<long long, kHueBins>& counts);
/// Histogram intersection of two histograms' shares: 1 = the same, 0 = disjoint.
double Intersection(const std::array<long long, kHueBins>& a,
                    const std::array<long long, kHueBins>& b);

/// One side of the comparison.
struct RealismSide {
  CloudStats stats;
  SegmentationReport segmentation;
  double over_share() const;   ///< over-segmented objects / objects
  double under_share() const;  ///< objects sharing a segment with another / objects
  double found_share() const;
};

/// What the simulated scenes take from the recordings: the camera's height above the
/// table and its pitch (medians of the estimated poses), the table's colour (median of
/// its points; a laminate of that colour) and the objects' (each labelled object's
/// median, the colours the simulated objects are drawn from). The rest is the
/// simulator's own: shapes, physics, light, the sensor model, prints.
struct MosdCamera {
  double above_support_m = 0.6;
  double pitch_deg = 45.0;
  std::optional<Rgb> table_rgb;
  std::vector<Rgb> object_palette;
};

struct RealismReport {
  RealismSide real, sim;
  int real_frames = 0;
  MosdCamera view;  ///< fitted to the recordings
};

/// The cropped, labelled cloud a simulated mOSD-like scene gives: scene `index` of
/// `seed`, of the kind mOSD's learn set has at that index (mod 45: 0-16 boxes apart,
/// 17-24 stacked boxes, 25-32 an object behind another, 33-44 clusters of cylinders),
/// seen from `view` with the given sensor preset.
PcdCloud SimulatedMosdCloud(std::uint64_t seed, int index, const MosdCamera& view,
                            const std::string& sensor);
/// The same with a camera of that sensor preset, reused from scene to scene.
PcdCloud SimulatedMosdCloud(std::uint64_t seed, int index, const MosdCamera& view,
                            const std::string& sensor, sim::RgbdCamera* camera);

/// The group of mOSD's learn set a frame belongs to, by its name: "learnN" or "sim_N"
/// (the simulated scenes follow the learn set's order): "boxes", "stacked", "occluded" or
/// "cylindric"; empty for any other name.
std::string MosdGroupOf(const std::string& name);

/// Runs the comparison. Throws std::runtime_error naming the path when the recordings
/// are missing, malformed or unlabelled, or the output folder cannot be made.
RealismReport EvalRealism(const RealismOptions& options);

std::string ToJson(const RealismReport& report);

}  // namespace scenecheck::harness
