#pragma once
// perception::MatchMemory: LINE-MOD's search is run again only where the frame changed.
//
// A camera at 30 frames/s that watches a scene at rest sees the same surfaces frame after
// frame, within the sensor's noise. LINE-MOD's search over a region (quantising its
// gradients and normals, and sliding every template over it) then finds what it found in
// the frame before, and it is most of recognition's time. The memory keeps, for each
// region searched, the frame's pixels there and LINE-MOD's matches; a later region those
// pixels hold, at about its scale, that is the same within the noise takes those
// matches, and recognition scores them again on the frame's own quantised orientations,
// so that each frame ranks the templates by its own noise. Everything after the search
// (localisation on the frame's own points, the silhouette, room and see-through checks,
// H-S verification) runs on every frame.
//
// "The same" is a model of the sensor's noise: a pixel has changed where its depth differs
// by more than the axial noise at its depth (which grows with the square of the depth, as a
// structured-light sensor's does), where a reading comes or goes, or where its colour moves
// by more than the colour noise. Noise flickers single pixels and the rim of a silhouette;
// what an object's move or a new object changes is an area. So pixels are the same when
// few changed pixels are left after the changed pixels are eroded by one (3 x 3).
//
// Segmentation's noise changes which segments share a region, so the regions of two
// frames are seldom the same rectangles: a region is recalled from one searched before
// that holds it, at about its scale, whose pixels in it are the same now as when it was
// searched (not as in the frame just before: a slow drift adds up until it is seen). Its
// matches that lie in the region are moved into the region's canonical pixels.
//
// One memory per stream of frames (a Pipeline owns one). Detect may fill it from several
// threads at once; NextFrame must not run during a Detect.

#include <memory>

namespace scenecheck::perception {

struct MatchMemoryParams {
  /// Off by default: a recalled region is scored again on each frame, but its candidates
  /// are the templates found when it was searched, and one a later frame's noise would
  /// lift over the threshold is not among them (docs/architecture.md: `stable` and type
  /// right fall by 1.3 and 2 points on the paper mix). On, LINE-MOD searches a static
  /// scene about once; off, every region of every frame (counted).
  bool enabled = false;
  /// A pixel's depth has changed when it moves by more than this plus
  /// depth_tolerance_per_m2_mm times the square of its depth in metres (the Xtion's axial
  /// noise is about 1.5 mm at 1 m and its quantisation step 3 mm at 1 m, 12 mm at 2 m).
  double depth_tolerance_mm = 4.0;
  double depth_tolerance_per_m2_mm = 6.0;
  /// A pixel's colour has changed when its three channels move by more than this in all.
  int colour_tolerance = 40;
  /// Pixels are the same when at most this many changed pixels are left after erosion
  /// (noise leaves a few at the rims of silhouettes; an object moved by 1 cm at 1.5 m
  /// leaves about 70).
  int max_changed_px = 24;
  /// A region searched before is recalled for one inside it at a scale at most this
  /// fraction off (a region's scale is the median depth of its segments' surfaces, and it
  /// moves with which segments it holds: a few per cent frame to frame).
  double max_scale_error = 0.05;
  /// ... and that holds it but for a rim at most this wide (source px): a segment's box
  /// moves by a pixel or two with the noise, and a region's margins around its segments
  /// are tens of pixels wide, so no match of an object lies in the rim.
  int max_outside_px = 8;
  /// A region searched is recalled for at most this many frames after it (then searched
  /// again), at most max_regions of them (the least recently used go first). Searching
  /// every fifth frame (4) does not give the fusion back its independence, and costs most
  /// of the gain: segmentation's noise makes new regions, which only the regions
  /// searched over many frames hold.
  int max_age_frames = 1000;
  int max_regions = 32;
  /// Recalled matches are scored again on each frame's own orientations (quantising the
  /// area they cover: about 4 ms a region, 12-14 ms a frame on the 15-object scene). Off,
  /// a recalled region's ranking is that of the frame it was searched in, which costs
  /// more accuracy (docs/architecture.md).
  bool rescore = true;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

class MatchMemory {
 public:
  /// Throws std::invalid_argument when params are invalid.
  explicit MatchMemory(MatchMemoryParams params = {});
  MatchMemory(MatchMemory&&) noexcept;
  MatchMemory& operator=(MatchMemory&&) noexcept;
  ~MatchMemory();

  /// What the frame just matched remembered becomes what the next recalls.
  void NextFrame();
  /// Regions of the frame since NextFrame whose matches were recalled, and searched.
  int recalled() const;
  int searched() const;
  const MatchMemoryParams& params() const;

  class Impl;  // match_memory.cpp; recognition reads and fills it
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace scenecheck::perception
