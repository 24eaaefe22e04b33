#pragma once
// What perception reports about one object hypothesis in one frame.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace scenecheck::perception {

/// Gravity-aligned oriented box in the world frame W: centre, extents along its own
/// x, y (the footprint, rotated by yaw_rad about world +z) and z (height).
struct OrientedBox {
  Eigen::Vector3d center_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;

  double bottom_z() const { return center_W.z() - 0.5 * size_m.z(); }
  double top_z() const { return center_W.z() + 0.5 * size_m.z(); }
  /// The four footprint corners (x, y in W), counter-clockwise.
  std::array<Eigen::Vector2d, 4> FootprintCorners() const;
  /// The eight corners in W: bit 0 of the index picks +x, bit 1 +y, bit 2 the top.
  std::array<Eigen::Vector3d, 8> Corners() const;
  /// Whether p_W lies in the box grown by `inflate_m` on every side.
  bool Contains(const Eigen::Vector3d& p_W, double inflate_m = 0.0) const;
};

/// The sources of the paper's KB (s_j in eq. 2). Their weights live in kb::WorldModelParams.
enum class Source : std::uint8_t {
  kSegmentation = 0,  ///< depth segmentation: untyped, similarity 1
  kLinemod = 1,       ///< LINE-MOD alone: typed, colour not verified
  kLinemodHs = 2,     ///< LINE-MOD verified by the Hue-Saturation histogram: typed, coloured
};
inline constexpr int kNumSources = 3;
std::string_view ToString(Source s);

/// Where a detection came from, so that no later stage has to work it out again.
struct Provenance {
  /// The segment (index into the frame's segments, after stacked copies were split) it
  /// is, was carved from, or whose region it was recognised in; -1 when none.
  int segment = -1;
  /// The LINE-MOD match behind a typed detection: the kLinemod and kLinemodHs detections
  /// of one match (the latter: its histogram verified it) carry the same number. -1 for
  /// segments and for detections made elsewhere.
  int match = -1;
};

/// Walls that segmentation saw curve about a vertical axis (a can, a cup, a bowl, a ball):
/// a solid of revolution, whose footprint is the disc about that axis.
struct RoundWalls {
  Eigen::Vector2d axis_W = Eigen::Vector2d::Zero();  ///< where the axis is, in W's xy
  double radius_m = 0.0;                             ///< of the walls about it
  bool inside = false;  ///< the walls face the axis: the inside of a hollow object
};

/// One detection in one frame. Value type; crosses the perception -> kb boundary.
struct Detection {
  Source source = Source::kSegmentation;
  std::optional<std::string> type;                ///< catalog type; none for segments
  std::optional<std::string> colour;              ///< colour name; none when not verified
  double similarity = 1.0;                        ///< c_ij of eq. 2, in [0, 1]; 1 for segments
  cv::Rect roi;                                   ///< image region (pixels)
  OrientedBox box_W;                              ///< 3D extent of the visible points, world frame
  std::array<std::uint8_t, 3> mean_rgb{0, 0, 0};  ///< mean colour of the object's pixels
  int num_points = 0;                             ///< depth points behind the detection
  /// How much its colour varies, shade aside: the standard deviation of the rg
  /// chromaticity of its bright pixels (segments only; 0 when unknown). At
  /// SegmentParams::printed_chroma_spread or more it is printed.
  double chroma_spread = 0.0;
  /// Segmentation did not see how deep the object is (its top hidden, only its front in
  /// view) and took it as deep as it is wide: the footprint (x, y) is partly a guess.
  bool depth_completed = false;
  /// Segmentation did not see the object's foot (something nearer hides it) and took its
  /// bottom down to the support plane under it: the bottom is a guess.
  bool bottom_guessed = false;
  /// Segmentation saw its foot on another object (segments only): its bottom is that
  /// object's top, and nothing of it reaches lower.
  bool foot_on_object = false;
  /// Segmentation saw no top face on it (segments only): its height is only a lower
  /// bound, as of a pin's body beside a nearer one whose neck hides the rest.
  bool top_hidden = false;
  /// Its walls are round (segments only): the footprint is their disc's square.
  std::optional<RoundWalls> round;
  Provenance from;
};

/// A candidate that a stage of perception turned down, with the reason: kept so that a
/// report or overlay can say why an object was not found.
struct Rejection {
  std::string stage;                ///< "match", "verify", "split"
  std::string reason;               ///< a fixed phrase per rule, e.g. "outline not seen"
  std::optional<std::string> type;  ///< the model a match was of; none for segments
  double score = 0.0;               ///< LINE-MOD similarity or H-S correlation, 0 when none applies
  cv::Rect roi;                     ///< image region (pixels)
  int segment = -1;                 ///< the segment it concerned (as Provenance::segment)
};

}  // namespace scenecheck::perception
