#pragma once
// The robot's temporal knowledge base of objects (paper: "Scene Interpretation",
// eq. 2-5 and 7): confidences, field-of-view expectations, weighted types and colours,
// location fusion, gripper updates and occluded bottoms.

#include <Eigen/Geometry>
#include <array>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "scenecheck/kb/relation_params.h"
#include "scenecheck/perception/camera.h"
#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/support_plane.h"
#include "scenecheck/perception/view_model.h"

namespace scenecheck::kb {

using perception::Detection;
using perception::OrientedBox;
using perception::Source;
using perception::SupportPlane;

/// Every constant of the paper's KB, with its unit. Validate() checks them once.
struct WorldModelParams {
  /// w_j of eq. 2 per source, indexed by Source. LINE-MOD&HS weighs more than LINE-MOD.
  std::array<double, perception::kNumSources> source_weight{0.25, 0.2, 0.3};
  double unseen_decay = 0.1;  ///< eq. 2: confidence lost per frame when expected but unseen
  double def_dist_m = 2.5;    ///< eq. 3: full expectation up to this camera distance
  double max_dist_m = 3.5;    ///< eq. 3: no expectation beyond this distance
  /// A centre this close to the image border is not expected; negative: a centre up to
  /// that far outside the image still is (a view wider than the image).
  double fov_margin_px = 10.0;
  double occlusion_margin_m = 0.05;  ///< hidden when the depth image is nearer by more than this
  double associate_min_iou = 0.05;   ///< 3D IoU that makes a detection update an object
  double associate_max_center_m = 0.05;  ///< or centres at most this far apart
  /// or the smaller box lies at least this fraction inside the larger (a recognition of a
  /// small type on a large segment: one object, whatever their IoU)
  double associate_min_inside = 0.7;
  /// Beyond the paper: a LINE-MOD detection without its H-S verification that shares
  /// volume (associate_min_iou, or associate_min_inside of it) with a segment larger than
  /// its model by more than this (largest
  /// footprint side, or height) is a template matched on a part of a larger object (a
  /// block on a box's stripe, on a pin's body): no evidence of an object; it is dropped.
  /// Segments grow by depth noise and by the completion of unseen depth. The same margin
  /// tells a match that stands across its segment (see TurnToSegment in world_model.cpp:
  /// the template of a box's quarter-turned view) from one that fits it.
  double model_fit_margin_m = 0.04;
  /// Two KB objects whose boxes have at least this 3D IoU are one object (solids do not
  /// interpenetrate): the less confident is dropped. 1 keeps only exact duplicates apart.
  /// So are two of which one's centre lies inside the other's box, where that box is its
  /// model's extent (see ObjectBelief::model_size_m).
  double duplicate_min_iou = 0.6;
  /// ... and so is a belief that shares at least this fraction of its volume with a
  /// modelled object's full extent (box errors of a few mm share far less).
  double duplicate_min_shared = 0.25;
  double report_min_confidence = 0.3;  ///< objects below this are kept but not believed
  double grasp_radius_m = 0.15;        ///< the object nearest the gripper within this is held
  /// Occlusion and see-through (beyond the paper): the KB's objects are drawn from the
  /// frame's camera and compared with its depth image (perception::ViewModel), one ray
  /// per view_stride_px x view_stride_px cell through each box shrunk by view_inset_m.
  int view_stride_px = 4;
  double view_inset_m = 0.01;
  /// hidden when at least this fraction of the cells with a depth reading is occluded
  double occlusion_min_fraction = 0.5;
  /// An unseen object where the camera sees through at least this fraction of the cells
  /// with a reading (and at least see_through_min_cells of them) is not there: eq. 7
  /// does not keep it under the object believed on it (a phantom under a plate).
  double see_through_min_fraction = 0.5;
  int see_through_min_cells = 4;
  /// A still scene is at rest: an object that no plane and none of its supports would
  /// hold rests on what lies under it where the camera cannot see. An object under its
  /// footprint whose top is lower than its bottom by more than RelationParams::on_max_gap_m
  /// (and whose box is not its model's extent) is raised to that bottom when the camera
  /// sees through under this fraction of the space between (cells with a reading), and
  /// when the object is held up then. In [0, 1]; 0: never.
  double hold_up_max_through_fraction = 0.2;
  /// ... and one that nothing under it can hold up, resting on supports that would not
  /// hold it, at one place (moving less than 5 mm a frame) for at least this long
  /// (Observation::stamp_s; a free fall moves an object by 7 cm in 0.12 s), rests on a
  /// support the camera cannot see (see SupportUnseen in world_model.cpp): a support it has
  /// that is not modelled extends under it, or else an object (untyped) is believed in the
  /// half of its footprint beyond its centre of mass, away from its supports, down to the
  /// plane under it; when no other belief takes that space, the camera does not see through
  /// it (hold_up_max_through_fraction), and the object then stands. Frames with one stamp
  /// (a stack observed as released, before the physics acts) are no time at rest.
  /// 0: never.
  double hidden_support_min_rest_s = 0.12;
  /// A belief whose seen cells (at least explained_min_cells of them) another belief's
  /// surface explains as well, at this fraction or more, while that one explains more
  /// of the image, is no evidence of an object of its own (a piece of a plate read apart,
  /// a second belief of one object): it is dropped. In (0, 1].
  double explained_min_fraction = 0.8;
  int explained_min_cells = 4;
  /// a cell is shared with a belief whose surface agrees with the reading as well or
  /// better, give or take this (m)
  double view_share_margin_m = 0.01;
  double plane_merge_m = 0.03;  ///< observed planes this close in height are one plane
  /// A segment of a modelled object thinner than the model by more than this along a
  /// footprint axis is completed to the model's extent away from the camera.
  double complete_min_deficit_m = 0.01;
  /// Beyond the paper: a segment seen alone (no recognition with it) whose bottom is
  /// within this of a modelled object's and that is taller than its model by more than
  /// this contradicts the model (a 9 cm column once matched as a 6 cm block): its weight
  /// comes off the type's, which is dropped at 0.
  double model_contradiction_m = 0.02;
  /// A segment whose footprint depth segmentation guessed (Detection::depth_completed)
  /// weighs this fraction of its weight in the fused footprint (eq. 5: centre x, y, sides
  /// and yaw; its height counts in full) of an object whose footprint has been seen, in
  /// [0, 1]: a far box whose top is read in some frames and not in others keeps the
  /// shape it showed. Guesses alone are fused in full; when the first seen footprint
  /// comes, the guesses fused until then weigh this fraction against it, and so do those
  /// of its own frame.
  double completed_footprint_weight = 0.1;
  /// The same for the bottom of a segment whose foot segmentation did not see and took
  /// down to the support plane (Detection::bottom_guessed), once a segment of the object
  /// saw its foot (the top, and a recognised model's bottom, count in full), in [0, 1]: a
  /// board seen resting on two supports is not grown down through them in the frames
  /// where the supports under it looked like what hides its foot. A foot seen is a
  /// measurement and a guess is not, however many frames made it.
  double guessed_bottom_weight = 0.1;
  bool use_model_extent = true;  ///< false: boxes are the fused detections' extents only
  RelationParams relations;      ///< eq. 7 uses on() of the previous state

  void Validate() const;  ///< throws std::invalid_argument naming the first bad field
};

/// The camera view an observation was taken from: what the KB may expect to see.
struct View {
  /// Defaults to an Asus Xtion Pro Live (the paper's sensor) at 640x480, range 0.8-3.5 m.
  perception::CameraIntrinsics K{640, 480, 570.3, 570.3, 319.5, 239.5, 0.8, 3.5};
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  cv::Mat depth;  ///< CV_32FC1 metres, optional: used to tell occluded from absent
};

/// What the robot knows of its gripper from its own sensors and kinematics.
struct GripperState {
  bool holding = false;  ///< the gripper senses an object in it
  /// Centre of the grasp (where a held object's centre is). In the frame where holding
  /// turns true it is where the gripper closed; where it turns false, where it opened.
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
};

/// One update of the KB: everything perceived in one frame, and the robot's own state.
struct Observation {
  int frame = 0;
  double stamp_s = 0.0;
  std::vector<Detection> detections;
  std::vector<SupportPlane> planes;
  View view;
  GripperState gripper;
};

/// What the KB believes about one object.
struct ObjectBelief {
  int id = 0;                         ///< stable KB id; printed as "kb<id>"
  OrientedBox box_W;                  ///< fused location (eq. 5) and extent
  double confidence = 0.0;            ///< c_i of eq. 2, in [0, 1]
  std::optional<std::string> type;    ///< heaviest of type_weights, none if untyped
  std::optional<std::string> colour;  ///< heaviest of colour_weights
  std::map<std::string, double> type_weights;
  std::map<std::string, double> colour_weights;
  bool held = false;  ///< in the robot's gripper
  int last_seen_frame = -1;
  /// The extent of the model of `type` (x, y, z), from its LINE-MOD&HS detections (which
  /// carry the catalog size); none until one of the interpreted type arrived. Beyond the
  /// paper: a modelled object's box takes the model's extent, and a segment of it, which
  /// shows only the faces towards the camera, is completed away from the camera.
  std::optional<Eigen::Vector3d> model_size_m;
  std::optional<std::string> model_type;  ///< the type model_size_m belongs to
  /// A detection whose footprint was seen whole (not Detection::depth_completed) has been
  /// fused into box_W: guessed footprints weigh completed_footprint_weight.
  bool footprint_seen = false;
  /// A segment whose foot was seen (not Detection::bottom_guessed) has been fused into
  /// box_W: guessed bottoms weigh guessed_bottom_weight.
  bool bottom_seen = false;
  /// Frames in which a detection of its own was fused into it, and frames in which one
  /// detection took in both it and another belief (JoinedDetections): the reading seen
  /// more often decides whether such a detection is the two of them or one object.
  int alone_frames = 0;
  int joined_frames = 0;
  /// Since when (Observation::stamp_s) nothing has held it up (HoldUp in world_model.cpp)
  /// while its centre moved less than 5 mm a frame (from unsupported_at_W, the last
  /// frame's); negative: it is held up.
  double unsupported_since_s = -1.0;
  Eigen::Vector3d unsupported_at_W = Eigen::Vector3d::Zero();
  /// Believed because an object at rest needs it to stand (a support the camera cannot
  /// see, SupportUnseen), not from a detection.
  bool inferred = false;
};

/// Eq. 3 (Fig. 5): expectation in [0, 1] that an object centred at p_W is detected from
/// view, by distance to the camera and the angular field; no occlusion test.
double FieldOfViewCoefficient(const Eigen::Vector3d& p_W, const View& view,
                              const WorldModelParams& params);

/// The view model's comparison parameters that params set.
perception::ViewModelParams ViewModelParamsOf(const WorldModelParams& params);

/// True when view.depth shows something nearer than the box at occlusion_min_fraction or
/// more of its cells with a reading (perception::ViewModel). False without a depth image.
bool IsOccluded(const perception::SolidView& seen, const WorldModelParams& params);
/// The same for one box on its own (it draws a view model for the call; the KB draws one
/// for all its objects per frame).
bool IsOccluded(const OrientedBox& box_W, const View& view, const WorldModelParams& params);

/// True when the camera sees through the box where its surface should be at
/// see_through_min_fraction of its cells with a reading, and see_through_min_cells.
bool IsSeenThrough(const perception::SolidView& seen, const WorldModelParams& params);

/// f of eq. 2 for a KB object: FieldOfViewCoefficient, 0 when IsOccluded.
double ExpectedVisibility(const OrientedBox& box_W, const View& view,
                          const WorldModelParams& params);

/// The temporal world model. Update() once per observed frame.
class WorldModel {
 public:
  /// Throws std::invalid_argument when params are invalid.
  explicit WorldModel(WorldModelParams params = {});

  /// Folds one frame into the KB (eq. 2-5, 7, gripper). Throws std::invalid_argument on
  /// a malformed observation (bad similarity or box, depth image of the wrong type/size).
  void Update(const Observation& obs);

  /// Every object the KB keeps (confidence > 0), by id.
  const std::vector<ObjectBelief>& objects() const { return objects_; }
  /// Objects with confidence >= report_min_confidence: what the robot believes exists.
  std::vector<ObjectBelief> Believed() const;
  /// Support planes seen so far (fused by height), highest first.
  const std::vector<SupportPlane>& planes() const { return planes_; }
  const WorldModelParams& params() const { return params_; }
  /// Moves the belief of object `id` by delta_W, as a wrong estimate would have placed
  /// it (the harness injects belief errors this way). Throws std::out_of_range for an id
  /// the KB does not keep.
  void Displace(int id, const Eigen::Vector3d& delta_W);

 private:
  /// An observed plane joins the fused plane nearest in height or starts a new one.
  void FusePlanes(const std::vector<SupportPlane>& observed);
  /// A grasp takes the object nearest the grasp point; a release leaves it where the
  /// gripper opened.
  void FollowGripper(const GripperState& gripper);

  WorldModelParams params_;
  perception::ViewModel view_model_;
  std::vector<ObjectBelief> objects_;
  std::vector<SupportPlane> planes_;
  std::vector<int> plane_observations_;  ///< per fused plane: how many observations it has
  int next_id_ = 1;
  bool was_holding_ = false;
};

}  // namespace scenecheck::kb
