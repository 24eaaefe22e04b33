#pragma once
// `scenecheck eval segmentation DIR`: the segments perception makes of labelled real
// recordings, scored per object as the OSD/mOSD papers score them (Richtsfeld et al. 2012).
//
// Input: organised PCD files with a `label` field in the mOSD scheme: 0 no reading, 1-9
// (parts of) the support, 10k to 10k+9 (parts of) object k (k >= 2). Each labelled part
// (an object an occluder cuts in two has two) is scored as an object of its own, as mOSD
// scores model-free segmentation; merge_parts scores whole objects instead. The camera pose is
// estimated from the dominant support plane (perception/camera_pose.h). A segment's
// points are the pixels of its image region whose points lie in its box (grown by 1 cm
// sideways, above its bottom); a pixel in several boxes belongs to the smallest.

#include <functional>
#include <string>
#include <vector>

namespace scenecheck::harness {

struct SegmentationEvalOptions {
  std::string path;           ///< one PCD file or a folder of them (*.pcd, sorted)
  double min_range_m = 0.4;   ///< the sensor's valid depth range
  double max_range_m = 4.0;
  double camera_height_m = 0.0;  ///< above the floor, when known (0: not known)
  std::vector<std::string> settings;  ///< stack parameters, "group.name=value"
  /// A segment holding at least this share of an object's points counts for it
  /// (over-segmentation: two or more such segments; under-segmentation: a segment that
  /// counts for two or more objects).
  double part_share = 0.1;
  bool merge_parts = false;  ///< score objects (10k..10k+9 as one), not their parts
};

struct SegmentationScene {
  std::string file;
  int objects = 0;     ///< labelled objects with points in range
  int found = 0;       ///< best segment holds >= 50 % of the object and is >= 50 % it
  int over = 0;        ///< objects split into two or more segments
  int under = 0;       ///< segments that hold two or more objects
  int spurious = 0;    ///< segments of which under half the points are on any object
  int segments = 0;
  double mean_share = 0.0;  ///< mean over objects of the best segment's share of it
  bool pose_found = false;
  double drop_m = 0.0;      ///< camera above the support plane
  double tilt_deg = 0.0;    ///< support normal from the camera's up
  bool support_is_floor = false;
  double ms = 0.0;          ///< segmentation time of the frame
};

struct SegmentationReport {
  std::vector<SegmentationScene> scenes;
  int objects() const;
  int found() const;
  int over() const;
  int under() const;
  int spurious() const;
  int segments() const;
};

/// Throws std::runtime_error naming the file for a missing, malformed, unlabelled or
/// unorganised cloud, and the folder when it holds no PCD file.
SegmentationReport EvalSegmentation(const SegmentationEvalOptions& options,
                                    const std::function<void(const SegmentationScene&)>& on_scene = {});

std::string ToJson(const SegmentationReport& report);

}  // namespace scenecheck::harness
