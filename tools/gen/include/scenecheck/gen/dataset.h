#pragma once
// Synthetic datasets in the BOP layout (`scenecheck gen`): RGB, depth, visible masks,
// 6D poses, visibility and our own true facts, from a scene file or the random-scene
// generator, seen from a moving camera.
//
// DIR/camera.json, DIR/models/ (PLY in mm, models_info.json), DIR/scenecheck.json, and
// per BOP scene DIR/<split>/<scene_id:06d>/{scene_camera.json, scene_gt.json,
// scene_gt_info.json, scene_facts.json, rgb/, depth/, mask_visib/}. Frames are grouped
// into BOP scenes of frames_per_scene; a shard writes whole scenes (scene_id % N == I) and
// shard 0 the dataset-level files, so shards never write the same file and together
// write exactly the files of one unsharded run, byte for byte. Every file is written to
// a temporary name and renamed; a scene is finished when its scene_facts.json exists, so
// a rerun skips finished scenes and the frames already written of an unfinished one.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "scenecheck/sim/catalog.h"

namespace scenecheck::gen {

/// Which part of the work one process does: BOP scenes with scene_id % count == index.
struct Shard {
  int index = 0;
  int count = 1;
};

/// Parses "I/N" (0 <= I < N). Throws std::invalid_argument naming the text and the form.
Shard ParseShard(const std::string& text);

/// The shard a Slurm job array gives this process, read through env (getenv's contract:
/// null when unset): task (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) /
/// SLURM_ARRAY_TASK_STEP of SLURM_ARRAY_TASK_COUNT (MIN 0 and STEP 1 when unset). None
/// when SLURM_ARRAY_TASK_ID or SLURM_ARRAY_TASK_COUNT is unset. Throws
/// std::invalid_argument naming the variables when they are not whole numbers or the
/// task lies outside the array.
std::optional<Shard> ShardFromSlurm(const std::function<const char*(const char*)>& env);

/// Where the camera looks from. Per frame: an eye at a random azimuth around the target,
/// a horizontal distance and a height above it, looking at the target (+ jitter), level.
struct ViewParams {
  double distance_min_m = 1.0;  ///< horizontal distance eye - target
  double distance_max_m = 1.8;
  double height_min_m = 0.3;  ///< eye above the target
  double height_max_m = 0.9;
  double target_jitter_m = 0.1;      ///< the look-at point moves this much in x and y
  double support_clearance_m = 0.1;  ///< the eye stays this far outside the table

  void Validate() const;  ///< throws std::invalid_argument naming the first bad field
};

/// Everything a `gen` run needs.
struct GenOptions {
  std::string input;  ///< scene file, or generator spec ("random", "random:objects=10,...")
  int frames = 0;     ///< frames of the whole dataset (all shards)
  std::string out_dir;
  Shard shard;
  std::optional<std::uint64_t> seed;  ///< default: the scene file's seed, 0 for a generator
  int png_level = 1;                  ///< zlib level of rgb and depth PNGs, 0..9
  int frames_per_scene = 25;          ///< frames per BOP scene_id (part of the layout)
  std::string split = "train";
  int workers = 2;  ///< encoding and writing threads
  ViewParams view;

  /// Throws std::invalid_argument naming the first bad option.
  void Validate() const;
};

/// Progress of a run, reported from the thread that called Generate.
struct GenProgress {
  int frames_done = 0;   ///< written or found finished, of this shard
  int frames_total = 0;  ///< of this shard
  double elapsed_s = 0.0;
};

/// What a run did.
struct GenStats {
  int scenes_total = 0;     ///< BOP scenes of this shard
  int scenes_skipped = 0;   ///< already finished
  int frames_total = 0;     ///< of this shard
  int frames_rendered = 0;  ///< captured (for their truth; also when already written)
  int frames_written = 0;   ///< encoded and written
  double elapsed_s = 0.0;
};

/// Generates the shard's part of a dataset. Everything about the input and the output
/// folder is checked before the first file is written: bad input throws
/// std::invalid_argument / std::runtime_error naming the file or option and what was
/// expected, and leaves no output behind. A folder holding a dataset of other parameters
/// is refused, not mixed. on_progress (may be empty) is called now and then.
GenStats Generate(const GenOptions& options, const sim::Catalog& catalog,
                  const std::function<void(const GenProgress&)>& on_progress = {});

}  // namespace scenecheck::gen
