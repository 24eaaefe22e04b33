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

namespace scenecheck::perception {
class Pipeline;
}  // namespace scenecheck::perception

namespace scenecheck::harness {

struct PcdCloud;

struct SegmentationEvalOptions {
  std::string path;          ///< one PCD file or a folder of them (*.pcd, sorted)
  double min_range_m = 0.4;  ///< the sensor's valid depth range
  double max_range_m = 4.0;
  double camera_height_m = 0.0;       ///< above the floor, when known (0: not known)
  std::vector<std::string> settings;  ///< stack parameters, "group.name=value"
  /// A segment holding at least this share of an object's points counts for it
  /// (over-segmentation: two or more such segments; under-segmentation: a segment that
  /// counts for two or more objects).
  double part_share = 0.1;
  bool merge_parts = false;  ///< score objects (10k..10k+9 as one), not their parts
  /// Also run the whole stack (perception + KB, each frame given kSingleFrameRepeat
  /// times as a still scene) and score its on, on_table and clear facts against those of
  /// the labelled objects (each object's points as a gravity-aligned box, resting on the
  /// support when its lowest point is within 3 cm of it; eq. 6's predicates on them).
  bool facts = true;
  bool recognition = true;  ///< the stack's LINE-MOD + H-S (the process's recogniser)
  /// Recordings scored at once, one thread each; the report is the same for any number
  /// but its times. [1, 64].
  int jobs = 1;
  /// When set, DIR/<file stem>.png per scene: the segments in colours over the dimmed
  /// image, the labelled objects' outlines in white.
  std::string out_dir;
};

/// Frame-facts of one predicate: true positives, false positives, false negatives.
struct FactCounts {
  int tp = 0, fp = 0, fn = 0;
  double F() const {
    return tp == 0 ? (fp + fn == 0 ? 1.0 : 0.0) : 2.0 * tp / (2.0 * tp + fp + fn);
  }
};

struct SegmentationScene {
  std::string file;
  int objects = 0;        ///< labelled objects with points in range
  int found = 0;          ///< best segment holds >= 50 % of the object and is >= 50 % it
  int over = 0;           ///< objects split into two or more segments
  int under = 0;          ///< segments that hold two or more objects
  int under_objects = 0;  ///< objects such a segment holds (with another object)
  int spurious = 0;       ///< segments of which under half the points are on any object
  int segments = 0;
  double mean_share = 0.0;  ///< mean over objects of the best segment's share of it
  bool pose_found = false;
  double drop_m = 0.0;    ///< camera above the support plane
  double tilt_deg = 0.0;  ///< support normal from the camera's up
  bool support_is_floor = false;
  double ms = 0.0;                          ///< segmentation time of the frame
  std::vector<std::string> true_facts;      ///< from the labelled objects, named o<k>
  std::vector<std::string> believed_facts;  ///< the KB's, named after the objects matched
  FactCounts on, on_table, clear;
};

struct SegmentationReport {
  std::vector<SegmentationScene> scenes;
  int objects() const;
  int found() const;
  int over() const;
  int under() const;
  int under_objects() const;
  int spurious() const;
  int segments() const;
  FactCounts on() const;
  FactCounts on_table() const;
  FactCounts clear() const;
};

/// Throws std::runtime_error naming the file for a missing, malformed, unlabelled or
/// unorganised cloud, and the folder when it holds no PCD file.
SegmentationReport EvalSegmentation(
    const SegmentationEvalOptions& options,
    const std::function<void(const SegmentationScene&)>& on_scene = {});

std::string ToJson(const SegmentationReport& report);

/// Scores one labelled cloud (named `file` in messages) as EvalSegmentation scores each
/// file, with the given pipeline; `index` is the frame's index.
SegmentationScene ScoreCloud(const PcdCloud& cloud, const std::string& file,
                             const SegmentationEvalOptions& options, perception::Pipeline* pipeline,
                             int index);

}  // namespace scenecheck::harness
