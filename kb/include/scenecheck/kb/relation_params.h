#pragma once
// Thresholds of the spatial predicates (paper eq. 6, 8, 9). A header of its own because
// the world model needs them too (eq. 7 keeps the bottom of an on relation).

namespace scenecheck::kb {

/// Thresholds of the spatial predicates, with units. Validate() checks them once.
struct RelationParams {
  double on_max_gap_m = 0.025;        ///< eq. 6 UP: |bottom(i) - top(k)| at most this
  double on_min_overlap_m = 0.005;    ///< footprints must overlap this deep (not DC/EC)
  /// Of the objects an object's bottom meets, it rests on those whose top is within this
  /// of the highest one: a flat bottom cannot touch a top lower than that (box tops are
  /// measured to a few mm).
  double on_support_tie_m = 0.008;
  double support_max_gap_m = 0.025;   ///< on_table / on_ground: bottom within this of a plane
  double ground_height_m = 0.0;       ///< a plane at this height is the ground
  double ground_tolerance_m = 0.05;   ///< ... within this
  /// eq. 8: stable(i,k) when stability >= this. Chosen from `scenecheck eval stability`:
  /// for a top whose centre of mass is at its centre, eq. 8 (larger overhang per axis)
  /// falls to 0 exactly at the tipping point, so physics says "stable" for every value
  /// above 0; the sweep's best agreement is at 0.05-0.10 (85 of the 86 cases outside the
  /// 5 mm band, against 84 % at 0.5). 0.1 keeps a margin for box errors of a few mm.
  double stable_min_stability = 0.1;
  /// The world frame puts the ground at ground_height_m, so it supports objects even in
  /// frames where segmentation did not report it (the camera looking at a table top).
  bool assume_ground_plane = true;

  void Validate() const;  ///< throws std::invalid_argument naming the first bad field
};

}  // namespace scenecheck::kb
