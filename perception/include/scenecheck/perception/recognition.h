#pragma once
// Recognition of modelled objects (paper: "3D Object Recognition"): LINE-MOD templates
// (Hinterstoisser et al. 2012, OpenCV's cv::linemod: colour gradients on the silhouette +
// depth normals inside it), each match verified by the Hue-Saturation histogram of its
// template (V ignored). Both stages are reported as separate sources, as the KB weighs them.
//
// Scale comes from depth: templates are made, and frames matched, at one canonical depth.
// Each region to search (around a depth segment) is resampled so that its surface lies at
// canonical_depth_m, so one template per view covers the whole working range, and an
// object of the wrong size (a striped box seen as a black box farther away) does not fit.

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "scenecheck/perception/camera.h"
#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/rgbd_frame.h"
#include "scenecheck/perception/segmentation.h"

namespace scenecheck::perception {

class MatchMemory;  // match_memory.h

/// The colours of an object in one view: a CV_8UC3 BGR image and a CV_8UC1 mask
/// (non-zero on the object), of one size.
struct ColourView {
  cv::Mat bgr;
  cv::Mat mask;
};

/// One training view of a modelled object: what one template is made of.
struct TemplateView {
  std::string type;                                  ///< catalog type (the class LINE-MOD reports)
  std::string colour;                                ///< colour name reported by LINE-MOD&HS
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< bounding box in O (x, y, z)
  CameraIntrinsics K{640, 480, 577.3, 577.3, 319.5, 239.5, 0.05, 10.0};
  cv::Mat bgr;    ///< CV_8UC3, K's size
  cv::Mat depth;  ///< CV_32FC1 metres along the optical axis, 0 where nothing was hit
  cv::Mat mask;   ///< CV_8UC1, non-zero on the object
  /// Object frame O (centre of the bottom face, z up) in the camera's optical frame C.
  Eigen::Isometry3d X_CO = Eigen::Isometry3d::Identity();
  /// Rotational symmetry of the shape about O's z (rad): turning the object by it leaves
  /// its silhouette and depth unchanged. 2 pi: none; 0: any angle (a body of revolution).
  double shape_symmetry_rad = 6.283185307179586;
  /// The same view with the object turned by multiples of the shape's symmetry: one
  /// template, other colours (a beach ball's gores). Each adds a histogram.
  std::vector<ColourView> alternates;
};

/// What a trained model is made of. Saved with it; a change means retraining.
struct TemplateParams {
  /// LINE-MOD sampling step T per pyramid level (px). OpenCV's default is {5, 8}; 4 at the
  /// fine level localises to +-2 px and lets search regions grow in steps of 32 px rather
  /// than 160 (every level's width must divide by 16 and by its T).
  std::vector<int> pyramid_T_px{4, 8};
  // Colour-gradient modality (OpenCV's defaults): magnitudes of the Sobel gradient of the
  // strongest channel after a 7x7 Gaussian.
  float gradient_weak_threshold = 10.0f;    ///< matching: gradients weaker are ignored
  float gradient_strong_threshold = 55.0f;  ///< training: features are this strong
  int gradient_features = 63;               ///< per template at level 0 (<= 63)
  // Depth-normal modality.
  int normal_distance_threshold_mm = 4000;  ///< no normals beyond (OpenCV's 2000 is too near)
  int normal_difference_threshold_mm = 50;  ///< neighbours farther in depth are not surface
  int normal_features = 63;                 ///< per template at level 0 (<= 63)
  int normal_extract_threshold = 2;         ///< px from a different normal bin
  // Canonical scale.
  double canonical_depth_m = 1.2;     ///< median depth of an object's surface when matched
  double canonical_focal_px = 577.3;  ///< focal length at canonical scale (Xtion, VGA)
  int template_margin_px = 16;        ///< canonical training crop around the mask
  int background_grey = 128;          ///< colour behind the object in training images, so
                                      ///< that every object's silhouette has contrast
  // Hue-Saturation histogram (OpenCV HSV: H in [0, 180), S in [0, 256)).
  int hue_bins = 30;
  int saturation_bins = 16;
  /// Pixels whose max - min channel is below this (grey levels) have no measurable hue
  /// at the sensor's noise: they count in one achromatic bin (hue 0, saturation 0).
  int achromatic_chroma = 16;
  int histogram_erode_px = 2;  ///< histogram pixels lie this far inside the mask
  /// The ring just outside a template's outline where a match must show an edge of the
  /// object (see MatchParams::min_silhouette_fraction): canonical px from the mask.
  int silhouette_inner_px = 2;
  int silhouette_outer_px = 5;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
  /// Every field as text, in a fixed order: equal text, equal model (for cache keys).
  std::string Describe() const;
};

/// Matching and localisation. Not part of the model: may differ at every Detect.
struct MatchParams {
  double min_similarity = 0.80;            ///< LINE-MOD similarity threshold (paper: 80 %)
  double min_histogram_correlation = 0.4;  ///< H-S histogram correlation (paper: 0.4)
  /// Non-maximum suppression: of two matches whose image regions overlap by more than this
  /// fraction of the smaller one, the less similar is dropped (per type).
  double nms_overlap = 0.5;
  /// Report at most one detection per source and object (the best type): the KB takes one
  /// detection per source per object. False reports every type that matched (the paper's
  /// confusion tables count them).
  bool best_type_only = true;
  /// A smaller match inside a larger one whose similarity is at most this much lower is
  /// a part of the larger object (a block template on a pin's body), whichever is higher.
  double part_similarity_margin = 0.03;
  // Search regions around segments.
  double region_margin_fraction = 0.3;  ///< a segment's region grows by this of its size
  int region_margin_px = 48;            ///< ... plus this (canonical px; >= 8 T at level 0,
                                        ///< which LINE-MOD's refinement needs)
  int max_region_px = 960;              ///< canonical regions larger than this are cut
  /// A segment may be a part of an object at most this much larger (largest sides):
  /// larger types are not searched in its region.
  double max_part_ratio = 2.5;
  double max_part_margin_m = 0.05;
  /// A region where nothing matched is tried again at these multiples of its scale (a
  /// segment's depth misjudges the object's when it is a part of it); empty: no retry.
  std::vector<double> retry_scales{0.92, 1.08};
  double max_region_depth_spread = 0.25;  ///< segments whose canonical scales differ by
                                          ///< less than this fraction share a region
  /// A segment whose own scale differs from its merged region's by more than this, on
  /// which only models shorter than it matched there, is matched again in a region of its
  /// own at its own scale: LINE-MOD's templates tolerate little more (retry_scales), and
  /// a pin matched at the scale of a box 25 cm behind it, 15 % off, fails its silhouette
  /// check while a block template on its body passes. When nothing matches at its own
  /// scale either, those shorter matches are dropped as parts of it. (Matching every
  /// segment at its own scale costs twice the time: the merged regions share a canvas.)
  double max_region_scale_error = 0.10;
  // Localisation from the depth inside the template mask.
  double surface_band_m = 0.03;            ///< depth beyond the template's own depth range
  double min_height_above_plane_m = 0.01;  ///< nearer a support plane is the support
  double min_surface_fraction = 0.5;       ///< mask pixels on the object's surface, at least
  double min_inside_fraction = 0.8;        ///< surface points inside the fitted box, at least
  /// A match whose model is taller, by more than this, than the room between the support
  /// plane under it and the highest point seen of it is not that object: a camera above
  /// the objects sees their tops, and nearer objects hide only lower parts. (A black box
  /// matched by the striped box's template of the same outline, whose low-saturation
  /// colours the H-S histogram does not tell apart.)
  double max_height_excess_m = 0.03;
  /// Of the ring just outside the template's outline, at least this fraction must show
  /// the object's edge: no reading, farther than the object, its support, or a colour the
  /// object's own surface does not have. A template matched on a part of a larger object
  /// (a block on a pin's body) has the object all around it and fails.
  double min_silhouette_fraction = 0.75;
  /// A match of a box-shaped model (not a body of revolution, whose box is not its
  /// shape) stands where its box would be seen: when more than this fraction of the
  /// box's read cells show a surface farther than the box (the view model's
  /// ViewModel::Compare at a 2 px stride, alone), the camera sees through where the
  /// object would stand, and the match is dropped (a box model matched on a smaller pile
  /// of blocks, the table seen past it). 1: no such check.
  double max_see_through_fraction = 0.1;
  double same_colour_fraction = 0.1;  ///< a ring pixel whose bin holds at least this
                                      ///< fraction of the surface's commonest bin has its colour
  double box_inflate_m = 0.015;       ///< ... inflated by this
  double extreme_fraction = 0.01;     ///< extents from these quantiles of the points
  double yaw_search_rad = 0.14;       ///< yaw refined within this of the template's
  double yaw_step_rad = 0.0175;
  int min_points = 20;    ///< surface points of a match, at least
  int max_points = 2500;  ///< points used for the box (subsampled)
  bool parallel = true;   ///< regions in parallel (cv::parallel_for_)

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// H-S histogram (V ignored) of the masked pixels of a BGR image: CV_32FC1,
/// hue_bins x saturation_bins, counts spread over neighbouring bins (1/4, 1/2, 1/4 along
/// hue, circularly since hue wraps at red, and along saturation). Empty mask: all zeros. Pixels of
/// low chroma go to bin (0, 0) (see TemplateParams::achromatic_chroma). The histogram templates
/// keep and that matching compares.
cv::Mat HsHistogram(const cv::Mat& bgr, const cv::Mat& mask, const TemplateParams& params);

/// Pearson correlation of two histograms (OpenCV's HISTCMP_CORREL), in [-1, 1].
double HistogramCorrelation(const cv::Mat& a, const cv::Mat& b);

/// The shape of one modelled type, as the recogniser was trained on it.
struct ModelShape {
  std::string type;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();  ///< bounding box in O (x, y, z)
  bool revolution = false;  ///< a body of revolution (pin, ball): no flat top to stack on
  /// The H-S histogram of all its views together (HsHistogram layout), scaled so that its
  /// largest bin is 1: the colours the model shows.
  cv::Mat colours;
};

/// Keeps freed memory in the process for reuse, once at a process's start: LINE-MOD's
/// match allocates its response maps afresh for every region it is given, and glibc's
/// defaults hand such blocks back to the kernel when they are freed, so that every frame
/// faults its pages in again (a third of recognition's time on a 15-object frame).
/// Blocks up to 32 MB come from the heap, and the heap keeps up to 256 MB free at its top.
/// Affects every allocation of the process; a library caller decides whether to call it.
void RetainFreedMemory();

/// LINE-MOD + H-S recogniser. Immutable after training or loading; Detect is const and
/// may be called from several threads.
class Recogniser {
 public:
  /// Builds templates from views. A view whose silhouette is too small for the feature
  /// counts adds no template (skipped() counts them). `tag` is stored with the model
  /// (the trainer's cache key). Throws std::invalid_argument for a malformed view or
  /// params, and when no view gives a template.
  static Recogniser Train(const std::vector<TemplateView>& views, const TemplateParams& params,
                          std::string tag = "", MatchParams match = {});
  /// Reads a model written by Save. Throws std::runtime_error naming the file when it is
  /// missing, unreadable, of another format or inconsistent.
  static Recogniser Load(const std::string& path, MatchParams match = {});
  /// Writes the model (cv::FileStorage; ".gz" compresses), whole or not at all
  /// (WriteOutputFile).
  /// Throws std::runtime_error naming the file when it cannot be written.
  void Save(const std::string& path) const;

  Recogniser(Recogniser&&) noexcept;
  Recogniser& operator=(Recogniser&&) noexcept;
  ~Recogniser();

  /// Recognises objects in the regions around the frame's depth segments (runs
  /// Segment(frame) first).
  std::vector<Detection> Detect(const RgbdFrame& frame) const;
  /// Recognises objects in the regions around the given segments (Segmenter::Run of the
  /// same frame). Returns kLinemod detections (type, similarity, no colour) and, for those
  /// whose histogram passes, kLinemodHs detections (type and colour). Each box_W is the
  /// object's full extent: catalog size, yaw from the template's view refined on the
  /// points, centre from the visible surface. Empty when nothing matches.
  std::vector<Detection> Detect(const RgbdFrame& frame, const SegmentResult& segments) const;
  /// As above with other matching parameters than the recogniser's own, and, when
  /// `rejections` is given, every match turned down appended to it with its reason. Each
  /// detection's `from` names the segment it was found on and its match (shared by the
  /// kLinemod and kLinemodHs detections of one match). Throws std::invalid_argument when
  /// the parameters are invalid. With a `memory`, a region the same as one it remembers
  /// takes that region's LINE-MOD matches instead of searching again, and every region
  /// searched is remembered (see match_memory.h).
  std::vector<Detection> Detect(const RgbdFrame& frame, const SegmentResult& segments,
                                const MatchParams& params,
                                std::vector<Rejection>* rejections = nullptr,
                                MatchMemory* memory = nullptr) const;

  int num_templates() const;
  int skipped() const;  ///< training views that gave no template
  std::vector<std::string> types() const;
  /// One shape per type, in types() order.
  std::vector<ModelShape> shapes() const;
  int num_templates(const std::string& type) const;
  const TemplateParams& template_params() const;
  const MatchParams& params() const;
  const std::string& tag() const;

 private:
  void WriteModel(const std::string& file) const;  // Save's body, to a file of its own
  struct Impl;
  class DetectRun;  // the state and steps of one Detect call
  explicit Recogniser(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Parameters of SplitSegmentsByRecognition.
struct SplitByRecognitionParams {
  double inflate_m = 0.01;             ///< recognised boxes grow by this before carving
  int min_remainder_points = 60;       ///< smaller remainders of a segment are dropped
  double min_remainder_size_m = 0.03;  ///< ... and remainders whose largest side is smaller
                                       ///< (or whose middle side is less than half this)
  /// ... and remainders thinner than this whose points lie mostly within this of a
  /// recognised box: a skin of a recognised object's face left outside its box by depth
  /// noise and a few mm of misfit, not an object of its own. (A thin plate under a
  /// recognised block reaches beyond it, and is one.)
  double min_remainder_thickness_m = 0.02;
  double support_band_m = 0.01;  ///< points this close above a segment's bottom are
                                 ///< left out (its support, seen past its edges)
  /// Recognised objects that hold at most this fraction of a segment's points, all in a
  /// slab of this fraction of its height at its top or bottom, rest on it (or it on
  /// them): the segment is kept as it is.
  double slab_fraction = 0.3;
  int pixel_stride = 2;
  /// A recognised object whose box's bottom lies at most this above the top of what is
  /// under it (a support plane, a segment, another recognised object), or below it,
  /// rests on that top (SettleRecognised): the template's offset places a model only to a
  /// centimetre or so, and a pin on a 1.8 cm plate must neither sink into it nor float
  /// over it.
  double settle_max_m = 0.02;
  /// DropMatchesUnderAPrism: a segment reaching at least this above a recognised
  /// object's top has walls above it to compare ...
  double prism_min_rise_m = 0.02;
  /// ... and they go on past it when each face of the segment's footprint seen on both
  /// sides of that top lies as far inside the footprint on each, within this (medians).
  double prism_wall_tolerance_m = 0.005;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// A recognised object at the foot of a segment whose walls rise past its top unchanged
/// explains only the bottom of one taller object: a 9 cm column of a block's colour is
/// no block with a 3 cm box on it, since that box would have to be exactly as wide and as
/// deep as the block and set square on it. The walls are compared face by face of the
/// segment's footprint, in a band of 3 cm below the object's top and one above it: each
/// face seen in both lies as far inside the footprint in both (medians), and no face is
/// seen in one band only (an outline that changes there: a block across two others),
/// and the segment's footprint reaches past the object's by 2 cm at most on every side
/// (a board on a block of its colour reaches on to the bridge's other support).
/// Such matches (every detection of the match: LINE-MOD's and H-S's) are removed from
/// `recognised`, each appended to `rejections` (when given), and the segment stays one
/// object. Objects standing on something in the segment, and segments too little taller
/// than the object, are left alone.
void DropMatchesUnderAPrism(const RgbdFrame& frame, const std::vector<Detection>& segments,
                            std::vector<Detection>* recognised,
                            const SplitByRecognitionParams& params = {},
                            std::vector<Rejection>* rejections = nullptr);

/// "Recognition splits what segmentation cannot": a segment that holds recognised objects
/// (LINE-MOD&HS detections; LINE-MOD alone does not split) and more (touching objects that
/// Euclidean clustering merged) loses the recognised objects' points; the rest is refitted (box in
/// the segment's yaw, ROI). A segment that a recognition explains whole, or that one only touches
/// at its top or bottom (a recognised block on it), is kept as it is. Returns the new segment list;
/// a remainder keeps its segment's provenance. A segment replaced by the objects it holds, its
/// remainder dropped, is appended to `rejections` (when given) with the reason.
std::vector<Detection> SplitSegmentsByRecognition(const RgbdFrame& frame,
                                                  const std::vector<Detection>& segments,
                                                  const std::vector<Detection>& recognised,
                                                  const SplitByRecognitionParams& params = {},
                                                  std::vector<Rejection>* rejections = nullptr);

/// Objects rest on what is under them: each recognised detection (source not
/// kSegmentation) whose box's bottom lies at most params.settle_max_m above or below the
/// highest top under its centre, or, verified by H-S (a kLinemodHs detection of its
/// match), below it however deep, is moved onto it: two solids share no volume. Under the
/// centre are: a plane whose extent (hull) holds it, at its height there; the top of
/// another detection whose footprint holds it and whose top is below it, unless that
/// detection is a piece of the object itself: inside its box grown by
/// params.settle_max_m, or a segment seen mostly within its image region (its own pixels)
/// whose top lies more than params.settle_max_m over its bottom. Supports are taken as
/// they were before any move.
void SettleRecognised(const std::vector<SupportPlane>& planes,
                      const SplitByRecognitionParams& params, std::vector<Detection>* detections);

/// Parameters of SplitStackedCopies.
struct StackedCopiesParams {
  double height_tolerance_m = 0.015;  ///< |height - n * model height| at most this
  /// The footprint's diagonal at most the model's plus this (a segment's footprint grows
  /// with the depth noise: 1.5-2.5 cm on a 6 cm block at 1.6 m), its longer side at least
  /// the model's less this.
  double footprint_tolerance_m = 0.04;
  /// The segment's mean colour falls in a bin of the model's histogram that holds at
  /// least this fraction of its largest bin.
  double min_colour_share = 0.2;
  int max_copies = 4;  ///< taller segments are left whole

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Copies of one modelled box stacked square (two green blocks): colour does not split
/// them, and when they are aligned neither do their walls. A segment whose height is
/// n >= 2 times a flat-topped model's (within tolerance), whose footprint is no larger
/// than that model's (diagonals) and as long (longer sides), whose mean colour is one
/// the model shows, and that no model explains as one object (height and footprint both)
/// becomes n segments of equal height, one above the other; each ROI is its box
/// projected into the frame, within the segment's. `binning` gives the histograms' bins
/// (the recogniser's template_params()).
/// Other detections pass unchanged.
std::vector<Detection> SplitStackedCopies(const RgbdFrame& frame,
                                          const std::vector<Detection>& segments,
                                          const std::vector<ModelShape>& models,
                                          const StackedCopiesParams& params = {},
                                          const TemplateParams& binning = {});

}  // namespace scenecheck::perception
