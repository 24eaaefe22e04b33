#pragma once
// Perception + KB on recorded RGB-D frames, with no simulator (`scenecheck interpret`).
//
// Input: a scene folder in the BOP layout — scene_camera.json (per frame cam_K,
// cam_R_w2c, cam_t_w2c in mm, depth_scale), rgb/NNNNNN.png, depth/NNNNNN.png (uint16,
// depth_scale mm per unit) — or a folder holding such scene folders (one or two levels
// down). The camera pose must be given in a world frame with z up and the support
// surfaces horizontal (the robot's calibration and odometry provide it). When the scene
// folder also holds scene_facts.json (written by `scenecheck gen`), the believed facts
// are compared with those true facts frame by frame.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/harness/scenario.h"

namespace scenecheck::harness {

struct InterpretOptions {
  /// The sensor's valid depth range: readings outside it are none (counted per frame,
  /// InterpretedScene::outside_range). The default keeps a tabletop 0.4 m away.
  double min_range_m = 0.4;
  double max_range_m = 4.0;
  bool recognition = true;
  /// Times each recorded frame is given to the KB, as that many frames of a still scene
  /// (eq. 2 gathers confidence over frames: one frame of segmentation alone, weight 0.25,
  /// stays under eq. 4's 0.3). 0: a recording of one frame is given kSingleFrameRepeat
  /// times, longer ones once each.
  int repeat = 0;
  /// When set, per frame DIR/overlay/NNNNNN.png (the KB's boxes on the colour image) and
  /// DIR/map/NNNNNN.png (the KB's objects from above).
  std::string out_dir;
  /// Stack parameters, "group.name=value" (harness/stack_params.h).
  std::vector<std::string> settings;
  std::function<void(const std::string& scene_dir, const FrameRecord&)> on_frame;
};

/// A recording of one frame is a still scene seen for the frames the KB settles in.
inline constexpr int kSingleFrameRepeat = 10;

/// One recorded scene folder, interpreted.
struct InterpretedScene {
  std::string dir;
  bool has_truth = false;  ///< scene_facts.json was there: truth and agreement are filled
  std::vector<FrameRecord> frames;
  std::vector<Eigen::Isometry3d> X_WC;  ///< the camera pose used, per frame
  bool pose_estimated = false;          ///< from the support plane, not given
  /// Per frame, the share of depth readings outside the range (ignored).
  std::vector<double> outside_range;
  /// Per update of the KB (a repeated frame counts each time): wall time of segmentation,
  /// recognition and the KB with its relations (ms).
  std::vector<double> segment_ms, recognise_ms, kb_ms;
  std::string pddl;
};

/// The scene folders under `dir` (itself, or one or two levels down), sorted.
/// Throws std::runtime_error naming `dir` when there is none.
std::vector<std::string> FindSceneFolders(const std::string& dir);

/// Interprets one scene folder. Throws std::runtime_error "<file>: <what was expected>"
/// for a missing or malformed file (no half-written output is the caller's concern).
InterpretedScene InterpretScene(const std::string& scene_dir, const InterpretOptions& options);

/// The share of readings (> 0) of a depth image outside [min_m, max_m]; 0 when none.
double OutsideRangeShare(const cv::Mat& depth, double min_m, double max_m);

/// Whether `path` is a PCD recording: a .pcd file, or a folder with .pcd files and no
/// scene_camera.json.
bool IsPcdRecording(const std::string& path);

/// Interprets a PCD recording as one sequence of frames (a file, or a folder's files in
/// the order of the numbers in their names): the intrinsics fitted to the first cloud,
/// the camera pose estimated from its support plane (perception/camera_pose.h;
/// camera_height_m when known) and kept for the whole recording, as from a static camera.
/// Throws std::runtime_error naming the file for a bad cloud, or when no support plane is
/// found to set the camera's pose from.
InterpretedScene InterpretPcd(const std::string& path, const InterpretOptions& options,
                              double camera_height_m = 0.0, std::string* pose_note = nullptr);

/// The camera of a TUM RGB-D recording (its lists give no intrinsics): the defaults are
/// the dataset's for its own Kinects ("ROS default"); depth PNGs hold depth_factor units
/// per metre.
struct TumIntrinsics {
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  double depth_factor = 5000.0;
};

/// Whether `path` is a TUM RGB-D recording: a folder with rgb.txt and depth.txt.
bool IsTumRecording(const std::string& path);

/// Interprets a TUM RGB-D recording as one sequence: each depth image (depth.txt) with
/// the colour image nearest in time (rgb.txt), the pose estimated from the first as for
/// PCD. Throws std::runtime_error naming the list and line for a malformed entry or an
/// absent image, or the image that cannot be read.
InterpretedScene InterpretTum(const std::string& path, const InterpretOptions& options,
                              const TumIntrinsics& intrinsics = {}, double camera_height_m = 0.0,
                              std::string* pose_note = nullptr);

std::string ToJson(const std::vector<InterpretedScene>& scenes);

}  // namespace scenecheck::harness
