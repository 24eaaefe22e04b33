#include "scenecheck/harness/stack_params.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <variant>

namespace scenecheck::harness {
namespace {

template <typename S>
struct Field {
  const char* name;
  std::variant<double S::*, int S::*, bool S::*> member;
};

// white: white balance
const std::vector<Field<perception::WhiteBalanceParams>>& WhiteFields() {
  static const std::vector<Field<perception::WhiteBalanceParams>> fields{
      {"enabled", &perception::WhiteBalanceParams::enabled},
      {"pixel_stride", &perception::WhiteBalanceParams::pixel_stride},
      {"minkowski_p", &perception::WhiteBalanceParams::minkowski_p},
      {"grey_chroma", &perception::WhiteBalanceParams::grey_chroma},
      {"iterations", &perception::WhiteBalanceParams::iterations},
      {"min_grey_fraction", &perception::WhiteBalanceParams::min_grey_fraction},
      {"min_level", &perception::WhiteBalanceParams::min_level},
      {"max_level", &perception::WhiteBalanceParams::max_level},
      {"max_gain", &perception::WhiteBalanceParams::max_gain},
      {"uncertainty_deg", &perception::WhiteBalanceParams::uncertainty_deg},
  };
  return fields;
}

// seg: segmentation
const std::vector<Field<perception::SegmentParams>>& SegFields() {
  static const std::vector<Field<perception::SegmentParams>> fields{
      {"pixel_stride", &perception::SegmentParams::pixel_stride},
      {"plane_distance_m", &perception::SegmentParams::plane_distance_m},
      {"plane_max_tilt_rad", &perception::SegmentParams::plane_max_tilt_rad},
      {"plane_min_inliers", &perception::SegmentParams::plane_min_inliers},
      {"max_planes", &perception::SegmentParams::max_planes},
      {"min_height_above_plane_m", &perception::SegmentParams::min_height_above_plane_m},
      {"cluster_tolerance_m", &perception::SegmentParams::cluster_tolerance_m},
      {"min_cluster_points", &perception::SegmentParams::min_cluster_points},
      {"min_cluster_area_m2", &perception::SegmentParams::min_cluster_area_m2},
      {"min_object_size_m", &perception::SegmentParams::min_object_size_m},
      {"keep_hidden_strips", &perception::SegmentParams::keep_hidden_strips},
      {"max_object_size_m", &perception::SegmentParams::max_object_size_m},
      {"drop_structure", &perception::SegmentParams::drop_structure},
      {"max_gap_to_support_m", &perception::SegmentParams::max_gap_to_support_m},
      {"support_gap_fraction", &perception::SegmentParams::support_gap_fraction},
      {"split_by_colour", &perception::SegmentParams::split_by_colour},
      {"colour_split_hue_deg", &perception::SegmentParams::colour_split_hue_deg},
      {"split_at_surfaces", &perception::SegmentParams::split_at_surfaces},
      {"plane_sample_points", &perception::SegmentParams::plane_sample_points},
      {"plane_max_iterations", &perception::SegmentParams::plane_max_iterations},
      {"plane_extent_margin_m", &perception::SegmentParams::plane_extent_margin_m},
      {"plane_unseen_extent_m", &perception::SegmentParams::plane_unseen_extent_m},
      {"max_readable_incidence_deg", &perception::SegmentParams::max_readable_incidence_deg},
      {"edge_min_columns", &perception::SegmentParams::edge_min_columns},
      {"edge_min_face_height_m", &perception::SegmentParams::edge_min_face_height_m},
      {"depth_sigma_per_m2", &perception::SegmentParams::depth_sigma_per_m2},
      {"noise_sigmas", &perception::SegmentParams::noise_sigmas},
      {"link_noise_sigmas", &perception::SegmentParams::link_noise_sigmas},
      {"min_split_part_height_m", &perception::SegmentParams::min_split_part_height_m},
      {"min_plate_height_m", &perception::SegmentParams::min_plate_height_m},
      {"min_part_points", &perception::SegmentParams::min_part_points},
      {"colour_min_saturation", &perception::SegmentParams::colour_min_saturation},
      {"colour_min_value", &perception::SegmentParams::colour_min_value},
      {"grey_value_tolerance", &perception::SegmentParams::grey_value_tolerance},
      {"colour_min_region_points", &perception::SegmentParams::colour_min_region_points},
      {"stack_boundary_max_slope", &perception::SegmentParams::stack_boundary_max_slope},
      {"split_side_by_side_colour", &perception::SegmentParams::split_side_by_side_colour},
      {"side_split_min_width_m", &perception::SegmentParams::side_split_min_width_m},
      {"up_facing_max_tilt_rad", &perception::SegmentParams::up_facing_max_tilt_rad},
      {"surface_min_patch_points", &perception::SegmentParams::surface_min_patch_points},
      {"surface_max_continuation", &perception::SegmentParams::surface_max_continuation},
      {"complete_hidden_depth", &perception::SegmentParams::complete_hidden_depth},
      {"printed_chroma_spread", &perception::SegmentParams::printed_chroma_spread},
      {"merge_occluded_parts", &perception::SegmentParams::merge_occluded_parts},
      {"occluded_merge_height_m", &perception::SegmentParams::occluded_merge_height_m},
      {"occluded_merge_yaw_rad", &perception::SegmentParams::occluded_merge_yaw_rad},
      {"occluded_merge_max_gap_m", &perception::SegmentParams::occluded_merge_max_gap_m},
      {"occluded_merge_colour", &perception::SegmentParams::occluded_merge_colour},
      {"occluded_merge_hidden_m", &perception::SegmentParams::occluded_merge_hidden_m},
      {"merge_interpenetrating", &perception::SegmentParams::merge_interpenetrating},
      {"interpenetration_fraction", &perception::SegmentParams::interpenetration_fraction},
      {"interpenetration_depth_m", &perception::SegmentParams::interpenetration_depth_m},
  };
  return fields;
}

// match: recognition (matching and localisation)
const std::vector<Field<perception::MatchParams>>& MatchFields() {
  static const std::vector<Field<perception::MatchParams>> fields{
      {"min_similarity", &perception::MatchParams::min_similarity},
      {"min_histogram_correlation", &perception::MatchParams::min_histogram_correlation},
      {"nms_overlap", &perception::MatchParams::nms_overlap},
      {"best_type_only", &perception::MatchParams::best_type_only},
      {"part_similarity_margin", &perception::MatchParams::part_similarity_margin},
      {"region_margin_fraction", &perception::MatchParams::region_margin_fraction},
      {"region_margin_px", &perception::MatchParams::region_margin_px},
      {"max_region_px", &perception::MatchParams::max_region_px},
      {"max_part_ratio", &perception::MatchParams::max_part_ratio},
      {"max_part_margin_m", &perception::MatchParams::max_part_margin_m},
      {"max_region_depth_spread", &perception::MatchParams::max_region_depth_spread},
      {"max_region_scale_error", &perception::MatchParams::max_region_scale_error},
      {"surface_band_m", &perception::MatchParams::surface_band_m},
      {"min_height_above_plane_m", &perception::MatchParams::min_height_above_plane_m},
      {"min_surface_fraction", &perception::MatchParams::min_surface_fraction},
      {"min_inside_fraction", &perception::MatchParams::min_inside_fraction},
      {"max_height_excess_m", &perception::MatchParams::max_height_excess_m},
      {"min_silhouette_fraction", &perception::MatchParams::min_silhouette_fraction},
      {"max_see_through_fraction", &perception::MatchParams::max_see_through_fraction},
      {"same_colour_fraction", &perception::MatchParams::same_colour_fraction},
      {"box_inflate_m", &perception::MatchParams::box_inflate_m},
      {"extreme_fraction", &perception::MatchParams::extreme_fraction},
      {"yaw_search_rad", &perception::MatchParams::yaw_search_rad},
      {"yaw_step_rad", &perception::MatchParams::yaw_step_rad},
      {"min_points", &perception::MatchParams::min_points},
      {"max_points", &perception::MatchParams::max_points},
      {"parallel", &perception::MatchParams::parallel},
  };
  return fields;
}

// reuse: LINE-MOD's matches kept for the regions that stay the same from frame to frame
const std::vector<Field<perception::MatchMemoryParams>>& ReuseFields() {
  static const std::vector<Field<perception::MatchMemoryParams>> fields{
      {"enabled", &perception::MatchMemoryParams::enabled},
      {"depth_tolerance_mm", &perception::MatchMemoryParams::depth_tolerance_mm},
      {"depth_tolerance_per_m2_mm", &perception::MatchMemoryParams::depth_tolerance_per_m2_mm},
      {"colour_tolerance", &perception::MatchMemoryParams::colour_tolerance},
      {"max_changed_px", &perception::MatchMemoryParams::max_changed_px},
      {"max_scale_error", &perception::MatchMemoryParams::max_scale_error},
      {"max_outside_px", &perception::MatchMemoryParams::max_outside_px},
      {"max_age_frames", &perception::MatchMemoryParams::max_age_frames},
      {"max_regions", &perception::MatchMemoryParams::max_regions},
      {"rescore", &perception::MatchMemoryParams::rescore},
  };
  return fields;
}

// stacked: stacked copies of one model split by its size
const std::vector<Field<perception::StackedCopiesParams>>& StackedFields() {
  static const std::vector<Field<perception::StackedCopiesParams>> fields{
      {"height_tolerance_m", &perception::StackedCopiesParams::height_tolerance_m},
      {"footprint_tolerance_m", &perception::StackedCopiesParams::footprint_tolerance_m},
      {"min_colour_share", &perception::StackedCopiesParams::min_colour_share},
      {"max_copies", &perception::StackedCopiesParams::max_copies},
  };
  return fields;
}

// split: segments split by what was recognised in them
const std::vector<Field<perception::SplitByRecognitionParams>>& SplitFields() {
  static const std::vector<Field<perception::SplitByRecognitionParams>> fields{
      {"inflate_m", &perception::SplitByRecognitionParams::inflate_m},
      {"min_remainder_points", &perception::SplitByRecognitionParams::min_remainder_points},
      {"min_remainder_size_m", &perception::SplitByRecognitionParams::min_remainder_size_m},
      {"min_remainder_thickness_m",
       &perception::SplitByRecognitionParams::min_remainder_thickness_m},
      {"support_band_m", &perception::SplitByRecognitionParams::support_band_m},
      {"slab_fraction", &perception::SplitByRecognitionParams::slab_fraction},
      {"pixel_stride", &perception::SplitByRecognitionParams::pixel_stride},
      {"settle_max_m", &perception::SplitByRecognitionParams::settle_max_m},
      {"prism_min_rise_m", &perception::SplitByRecognitionParams::prism_min_rise_m},
      {"prism_wall_tolerance_m", &perception::SplitByRecognitionParams::prism_wall_tolerance_m},
  };
  return fields;
}

// kb: the world model (eq. 2-5, 7)
const std::vector<Field<kb::WorldModelParams>>& KbFields() {
  static const std::vector<Field<kb::WorldModelParams>> fields{
      {"unseen_decay", &kb::WorldModelParams::unseen_decay},
      {"def_dist_m", &kb::WorldModelParams::def_dist_m},
      {"max_dist_m", &kb::WorldModelParams::max_dist_m},
      {"fov_margin_px", &kb::WorldModelParams::fov_margin_px},
      {"occlusion_margin_m", &kb::WorldModelParams::occlusion_margin_m},
      {"associate_min_iou", &kb::WorldModelParams::associate_min_iou},
      {"associate_max_center_m", &kb::WorldModelParams::associate_max_center_m},
      {"associate_min_inside", &kb::WorldModelParams::associate_min_inside},
      {"model_fit_margin_m", &kb::WorldModelParams::model_fit_margin_m},
      {"duplicate_min_iou", &kb::WorldModelParams::duplicate_min_iou},
      {"duplicate_min_shared", &kb::WorldModelParams::duplicate_min_shared},
      {"report_min_confidence", &kb::WorldModelParams::report_min_confidence},
      {"grasp_radius_m", &kb::WorldModelParams::grasp_radius_m},
      {"view_stride_px", &kb::WorldModelParams::view_stride_px},
      {"view_inset_m", &kb::WorldModelParams::view_inset_m},
      {"view_share_margin_m", &kb::WorldModelParams::view_share_margin_m},
      {"occlusion_min_fraction", &kb::WorldModelParams::occlusion_min_fraction},
      {"see_through_min_fraction", &kb::WorldModelParams::see_through_min_fraction},
      {"hold_up_max_through_fraction", &kb::WorldModelParams::hold_up_max_through_fraction},
      {"hidden_support_min_rest_s", &kb::WorldModelParams::hidden_support_min_rest_s},
      {"see_through_min_cells", &kb::WorldModelParams::see_through_min_cells},
      {"explained_min_fraction", &kb::WorldModelParams::explained_min_fraction},
      {"explained_min_cells", &kb::WorldModelParams::explained_min_cells},
      {"plane_merge_m", &kb::WorldModelParams::plane_merge_m},
      {"complete_min_deficit_m", &kb::WorldModelParams::complete_min_deficit_m},
      {"model_contradiction_m", &kb::WorldModelParams::model_contradiction_m},
      {"completed_footprint_weight", &kb::WorldModelParams::completed_footprint_weight},
      {"guessed_bottom_weight", &kb::WorldModelParams::guessed_bottom_weight},
      {"use_model_extent", &kb::WorldModelParams::use_model_extent},
  };
  return fields;
}

// rel: the spatial predicates (eq. 6, 8, 9)
const std::vector<Field<kb::RelationParams>>& RelFields() {
  static const std::vector<Field<kb::RelationParams>> fields{
      {"on_max_gap_m", &kb::RelationParams::on_max_gap_m},
      {"on_min_overlap_m", &kb::RelationParams::on_min_overlap_m},
      {"on_support_tie_m", &kb::RelationParams::on_support_tie_m},
      {"support_max_gap_m", &kb::RelationParams::support_max_gap_m},
      {"ground_height_m", &kb::RelationParams::ground_height_m},
      {"ground_tolerance_m", &kb::RelationParams::ground_tolerance_m},
      {"stable_min_stability", &kb::RelationParams::stable_min_stability},
      {"assume_ground_plane", &kb::RelationParams::assume_ground_plane},
  };
  return fields;
}

[[noreturn]] void Bad(const std::string& name, const std::string& value, const std::string& what) {
  throw std::invalid_argument("--set " + name + "=" + value + ": " + what);
}

double ParseReal(const std::string& name, const std::string& value) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || errno == ERANGE ||
      !std::isfinite(v)) {
    Bad(name, value, "expected a finite number");
  }
  return v;
}

template <typename S>
bool SetIn(S* params, const std::vector<Field<S>>& fields, const std::string& full,
           const std::string& field, const std::string& value) {
  for (const Field<S>& f : fields) {
    if (field != f.name) continue;
    S trial = *params;
    if (auto m = std::get_if<double S::*>(&f.member)) {
      trial.** m = ParseReal(full, value);
    } else if (auto m = std::get_if<int S::*>(&f.member)) {
      const double v = ParseReal(full, value);
      if (v != std::floor(v) || std::abs(v) > 1e9) Bad(full, value, "expected an integer");
      trial.** m = static_cast<int>(v);
    } else if (auto m = std::get_if<bool S::*>(&f.member)) {
      if (value == "true" || value == "1")
        trial.** m = true;
      else if (value == "false" || value == "0")
        trial.** m = false;
      else
        Bad(full, value, "expected true or false");
    }
    try {
      trial.Validate();
    } catch (const std::invalid_argument& e) {
      Bad(full, value, std::string("out of range: ") + e.what());
    }
    *params = trial;
    return true;
  }
  return false;
}

template <typename S>
bool GetIn(const S& params, const std::vector<Field<S>>& fields, const std::string& field,
           std::string* out) {
  for (const Field<S>& f : fields) {
    if (field != f.name) continue;
    std::ostringstream s;
    if (auto m = std::get_if<double S::*>(&f.member))
      s << params.**m;
    else if (auto m = std::get_if<int S::*>(&f.member))
      s << params.**m;
    else if (auto m = std::get_if<bool S::*>(&f.member))
      s << (params.**m ? "true" : "false");
    *out = s.str();
    return true;
  }
  return false;
}

std::pair<std::string, std::string> Split(const std::string& name) {
  const auto dot = name.find('.');
  if (dot == std::string::npos) return {name, ""};
  return {name.substr(0, dot), name.substr(dot + 1)};
}

}  // namespace

void SetParam(StackConfig* config, const std::string& name, const std::string& value) {
  const auto [group, field] = Split(name);
  bool known = false;
  if (group == "white")
    known = SetIn(&config->white, WhiteFields(), name, field, value);
  else if (group == "seg")
    known = SetIn(&config->seg, SegFields(), name, field, value);
  else if (group == "stacked")
    known = SetIn(&config->stacked, StackedFields(), name, field, value);
  else if (group == "match")
    known = SetIn(&config->match, MatchFields(), name, field, value);
  else if (group == "split")
    known = SetIn(&config->split, SplitFields(), name, field, value);
  else if (group == "reuse")
    known = SetIn(&config->reuse, ReuseFields(), name, field, value);
  else if (group == "kb")
    known = SetIn(&config->kb, KbFields(), name, field, value);
  else if (group == "rel")
    known = SetIn(&config->rel, RelFields(), name, field, value);
  else
    Bad(name, value,
        "unknown group '" + group +
            "' (expected white, seg, stacked, match, split, reuse, kb or rel)");
  if (!known) Bad(name, value, "unknown parameter (see `scenecheck params`)");
}

void SetParam(StackConfig* config, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument("--set " + assignment + ": expected group.name=value");
  }
  SetParam(config, assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::vector<std::string> ParamNames() {
  std::vector<std::string> out;
  for (const auto& f : WhiteFields()) out.push_back(std::string("white.") + f.name);
  for (const auto& f : SegFields()) out.push_back(std::string("seg.") + f.name);
  for (const auto& f : StackedFields()) out.push_back(std::string("stacked.") + f.name);
  for (const auto& f : MatchFields()) out.push_back(std::string("match.") + f.name);
  for (const auto& f : SplitFields()) out.push_back(std::string("split.") + f.name);
  for (const auto& f : ReuseFields()) out.push_back(std::string("reuse.") + f.name);
  for (const auto& f : KbFields()) out.push_back(std::string("kb.") + f.name);
  for (const auto& f : RelFields()) out.push_back(std::string("rel.") + f.name);
  return out;
}

std::string ParamValue(const StackConfig& config, const std::string& name) {
  const auto [group, field] = Split(name);
  std::string out;
  bool known = false;
  if (group == "white")
    known = GetIn(config.white, WhiteFields(), field, &out);
  else if (group == "seg")
    known = GetIn(config.seg, SegFields(), field, &out);
  else if (group == "stacked")
    known = GetIn(config.stacked, StackedFields(), field, &out);
  else if (group == "match")
    known = GetIn(config.match, MatchFields(), field, &out);
  else if (group == "split")
    known = GetIn(config.split, SplitFields(), field, &out);
  else if (group == "reuse")
    known = GetIn(config.reuse, ReuseFields(), field, &out);
  else if (group == "kb")
    known = GetIn(config.kb, KbFields(), field, &out);
  else if (group == "rel")
    known = GetIn(config.rel, RelFields(), field, &out);
  if (!known) throw std::invalid_argument("unknown stack parameter '" + name + "'");
  return out;
}

}  // namespace scenecheck::harness
