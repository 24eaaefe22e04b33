#pragma once
// Depth segmentation of unknown objects (paper: "the 3D point cloud ... is segmented
// using Euclidean clustering ... filtered considering both their sizes and whether they
// lie on the ground"): horizontal support planes by RANSAC, the points above the highest
// plane each stands over, Euclidean clusters of them, the splitting of touching objects
// that clustering merges (stacked colours, two colours side by side, a wall that ends at
// an up-facing surface), and one gravity-aligned box per object, filtered by size and
// support (a plane under it, or another object it rests on).

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "scenecheck/perception/detection.h"
#include "scenecheck/perception/rgbd_frame.h"
#include "scenecheck/perception/support_plane.h"

namespace scenecheck::perception {

/// Parameters of Segment(). Units in the names; Validate() checks them once.
struct SegmentParams {
  int pixel_stride = 2;                     ///< use every n-th pixel in u and v
  double plane_distance_m = 0.012;          ///< RANSAC inlier distance to a support plane
  double plane_max_tilt_rad = 0.17;         ///< a support plane's normal within this of world +z
  int plane_min_inliers = 800;              ///< smaller planes are not support surfaces
  int max_planes = 3;                       ///< horizontal planes sought (table, ground, ...)
  double min_height_above_plane_m = 0.008;  ///< object points start this far above a plane
  double cluster_tolerance_m = 0.015;       ///< Euclidean clustering distance
  int min_cluster_points = 12;              ///< after striding, at least
  double min_cluster_area_m2 = 1.0e-3;      ///< and at least this much surface seen (about
                                            ///< 3 x 3 cm): a 6 cm block 2.1 m away gives
                                            ///< 27 points at stride 2, a noise fragment
                                            ///< 1.5 m away as many (a 6 cm block 2.1 m away
                                            ///< gives 27 of them at stride 2)
  /// A cluster under min_cluster_area_m2 is kept when something nearer hides the rest of
  /// it (the first reading beyond its left or right end is nearer on most of its rows)
  /// and it reaches down to its support: the strip of a block behind a ball.
  bool keep_hidden_strips = true;
  double min_object_size_m = 0.02;          ///< largest box side at least this
  double max_object_size_m = 0.8;           ///< largest box side at most this
  /// Drop a cluster that continues into structure: surfaces above the object band (taller
  /// than max_object_size_m) or beyond every support's extent, with more of them there
  /// than the cluster holds (walls, cabinets, a room's corner beside the floor).
  bool drop_structure = true;
  double max_gap_to_support_m = 0.03;       ///< a cluster's bottom must be this close to a plane
  double support_gap_fraction = 0.15;       ///< ... or this fraction of its height above it
                                            ///< (a ball's bottom curves out of view)
  bool split_by_colour = true;              ///< split stacked regions of different colour
  double colour_split_hue_deg = 25.0;       ///< hue difference that separates regions
  bool split_at_surfaces = true;            ///< cut a cluster where its walls end at an
                                            ///< up-facing surface or turn

  // Support planes.
  int plane_sample_points = 2500;       ///< RANSAC runs on about this many of the
                                        ///< strided points on flat surfaces
  int plane_max_iterations = 200;       ///< RANSAC trials per plane
  double plane_extent_margin_m = 0.03;  ///< a point stands over a plane within this of
                                        ///< the plane's seen extent (convex hull)
  /// A plane goes on unread past its support's far edge, up to this far (m; 0: the seen
  /// extent only), where the camera meets it beyond max_readable_incidence_deg (the
  /// sensor returns nothing at so grazing an angle) or something nearer hides it, until
  /// the camera sees past it. A table top seen from 10-25 cm above it is read only on its
  /// near strip; what stands beyond still stands on it.
  double plane_unseen_extent_m = 0.5;
  double max_readable_incidence_deg = 75.0;
  /// A support the sensor reads nothing of (a table top below a camera a few centimetres
  /// above it): the level top edges of vertical faces at least edge_min_face_height_m
  /// tall, in at least edge_min_columns grid columns (0: never), make a plane there.
  int edge_min_columns = 40;
  double edge_min_face_height_m = 0.15;
  double depth_sigma_per_m2 = 1.425e-3;  ///< depth noise: sigma (m) = this * depth^2 (m^2);
                                         ///< structured-light sensors; 0 = noise-free
  double noise_sigmas = 3.0;             ///< object points also clear their plane by this
                                         ///< many sigmas of the height noise at their range
  /// Two readings of one surface are one surface (clustered) while they differ along the
  /// ray by at most this many sigmas of the difference of two readings at that depth:
  /// beyond about 1.9 m that is more than cluster_tolerance_m. Two: a grid of four
  /// neighbours per cell stays whole while more than half of its links hold.
  double link_noise_sigmas = 2.0;

  // Splitting touching objects.
  double min_split_part_height_m = 0.02;   ///< both parts of a horizontal cut at least this tall
  /// ... but the part below a cut at an up-facing surface where the walls above end (a
  /// plate under a block) at least this tall (a stack of two colours keeps the former:
  /// a shaded band at an object's foot is no plate)
  double min_plate_height_m = 0.01;
  int min_part_points = 12;                ///< smaller parts of a split cluster are dropped
  double colour_min_saturation = 0.25;     ///< below this (HSV S in [0, 1]) a pixel is grey
  double colour_min_value = 0.12;          ///< below this (HSV V in [0, 1]) a pixel is dark grey
  double grey_value_tolerance = 0.3;       ///< grey pixels of one region differ by at most this V
  int colour_min_region_points = 10;       ///< smaller colour regions join a neighbour
  double stack_boundary_max_slope = 0.35;  ///< a stacking boundary rises at most this (dz/dxy)
  bool split_side_by_side_colour = true;   ///< split a cluster of exactly two colour regions
                                           ///< that meet at a vertical boundary
  double side_split_min_width_m = 0.03;    ///< ... when each region is at least this wide
  double up_facing_max_tilt_rad = 0.21;    ///< an up-facing surface's normal within this of +z
  int surface_min_patch_points = 6;        ///< an up-facing patch that may end an object
  double surface_max_continuation = 0.75;  ///< cut unless this fraction of the walls above
                                           ///< the patch continue down past it
  bool complete_hidden_depth = true;       ///< an object whose top is hidden (not seen, or
                                           ///< under another) and whose footprint is thin
                                           ///< is taken as deep as it is wide
  /// A surface is printed when the rg chromaticity (r = R / (R + G + B), likewise g) of
  /// its bright pixels varies by at least this, a standard deviation (a block's one
  /// colour under shade and sensor noise: 0.005-0.02; packaging: 0.03-0.2). A print's
  /// colours say nothing of where one object ends: a colour boundary across it is a
  /// stack only where the walls above do not continue below, and two pieces of it split
  /// by something nearer may differ in colour. 1 or more: no surface is printed.
  double printed_chroma_spread = 0.03;
  /// Two parts of one object split in the image by something nearer (a box behind a
  /// pin) are joined: bottoms and tops within occluded_merge_height_m, footprints aligned
  /// within occluded_merge_yaw_rad (modulo a quarter turn) and at most
  /// occluded_merge_max_gap_m apart, mean colours within occluded_merge_colour per
  /// channel unless both parts are printed (printed_chroma_spread: two pieces of one
  /// print show different colours), and the space between them hidden: where the joined
  /// box would be seen, the depth image is no farther than its near surface plus
  /// occluded_merge_hidden_m (something in front of it, or it).
  bool merge_occluded_parts = true;
  double occluded_merge_height_m = 0.015;
  double occluded_merge_yaw_rad = 0.17;
  double occluded_merge_max_gap_m = 0.12;
  int occluded_merge_colour = 30;
  double occluded_merge_hidden_m = 0.03;
  /// Two solids share no volume: of two segments, when at least interpenetration_fraction
  /// of the seen points of one lie inside the other's box (interpenetration_depth_m in
  /// from its side faces, between its bottom and top), they are one object that clustering cut in
  /// two (a bowl's inside and outside, which meet only along a thin rim).
  bool merge_interpenetrating = true;
  double interpenetration_fraction = 0.5;
  double interpenetration_depth_m = 0.01;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Result of one segmentation: the planes, then one Detection per object (source
/// kSegmentation, similarity 1, no type). Empty vectors mean "nothing found".
struct SegmentResult {
  std::vector<SupportPlane> planes;  ///< sorted by height, highest first
  std::vector<Detection> objects;
};

/// Segments a frame. Keeps scratch buffers between calls so that a stream of frames
/// allocates nothing per frame in steady state; holds no other state.
class Segmenter {
 public:
  /// Throws std::invalid_argument when params are invalid (SegmentParams::Validate).
  explicit Segmenter(SegmentParams params = {});
  ~Segmenter();
  Segmenter(Segmenter&&) noexcept;
  Segmenter& operator=(Segmenter&&) noexcept;

  const SegmentParams& params() const { return params_; }
  /// Support planes and objects of one frame; empty when the frame has no valid depth.
  SegmentResult Run(const RgbdFrame& frame);

 private:
  struct Workspace;
  SegmentParams params_;
  std::unique_ptr<Workspace> ws_;
};

/// One-shot convenience: Segmenter(params).Run(frame).
SegmentResult Segment(const RgbdFrame& frame, const SegmentParams& params = {});

}  // namespace scenecheck::perception
