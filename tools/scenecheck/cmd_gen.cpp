// `scenecheck gen SCENE_OR_GENERATOR --frames N --out DIR`: a synthetic dataset in the
// BOP layout (tools/gen/include/scenecheck/gen/dataset.h).

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "scenecheck/gen/dataset.h"
#include "scenecheck/sim/catalog.h"

namespace scenecheck::cli {
namespace {

constexpr char kDescription[] =
    "generate a synthetic dataset in the BOP layout (RGB, depth, visible masks, 6D poses,\n"
    "visibility, true facts with stability) from a moving camera";

constexpr char kInputHelp[] =
    "a scene file (YAML), or a random-scene generator spec: 'random' or\n"
    "'random:key=value,...' with keys\n"
    "  kind=towers|near|free|mixed  what the scenes contain (default mixed):\n"
    "                               towers of 2-3 blocks (on), near pairs (eq. 9),\n"
    "                               no pairwise relation, or all three;\n"
    "                               or scenes of the grammar: broad (every motif),\n"
    "                               bridge, pyramid, plate, unknown (the first motif),\n"
    "                               grammar_mixed, grammar_free\n"
    "  objects=N                    objects per scene (default 10)\n"
    "  towers=N, near=N             towers / near pairs (default: from kind)\n"
    "  unknown=N                    free objects that are unknown_box (random size, colour)\n"
    "  tower_min=N, tower_max=N     blocks per tower (default 2, 3)\n"
    "  support=table|ground         where they stand (default table)\n"
    "  camera=PRESET                camera preset of sim/cameras.yaml (default xtion)\n"
    "  looks=plain|real             flat colours, or textured table and floor, walls, printed\n"
    "                               boxes, gloss, a drawn light direction (default: plain for\n"
    "                               towers..mixed, real for the grammar's kinds)\n"
    "e.g. random:kind=towers,objects=8. Each BOP scene is a new random scene.";

/// "1:05" / "1:02:03".
std::string Clock(double seconds) {
  const long s = seconds < 0 ? 0 : static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld", s / 60, s % 60);
  }
  return buf;
}

/// A one-line bar redrawn in place on a terminal.
void DrawProgress(const gen::GenProgress& p) {
  constexpr int kWidth = 30;
  const double fraction =
      p.frames_total > 0 ? static_cast<double>(p.frames_done) / p.frames_total : 1.0;
  const int filled = static_cast<int>(fraction * kWidth);
  const double rate = p.elapsed_s > 0.0 ? p.frames_done / p.elapsed_s : 0.0;
  const double left = rate > 0.0 ? (p.frames_total - p.frames_done) / rate : 0.0;
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\rgen [%s] %d/%d frames  %.1f frames/s  %s left ", bar.c_str(),
               p.frames_done, p.frames_total, rate, Clock(left).c_str());
  std::fflush(stderr);
}

struct GenArgs {
  gen::GenOptions options;
  std::string shard = "0/1";
  bool shard_given = false;
  std::uint64_t seed = 0;
  bool seed_given = false;
};

int Gen(GenArgs& args, const std::string& catalog_path) {
  args.options.shard = gen::ParseShard(args.shard);
  if (!args.shard_given) {
    if (const std::optional<gen::Shard> s = gen::ShardFromSlurm(std::getenv)) {
      args.options.shard = *s;
      std::cout << "gen: shard " << s->index << '/' << s->count
                << " from the Slurm job array (SLURM_ARRAY_TASK_ID)" << std::endl;
    }
  }
  if (args.seed_given) args.options.seed = args.seed;
  const sim::Catalog catalog = sim::Catalog::Load(catalog_path);
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  std::function<void(const gen::GenProgress&)> progress;
  if (terminal) progress = DrawProgress;
  const gen::GenStats stats = gen::Generate(args.options, catalog, progress);
  if (terminal) std::fputc('\n', stderr);
  const double rate = stats.elapsed_s > 0.0 ? stats.frames_written / stats.elapsed_s : 0.0;
  std::cout << "gen: shard " << args.options.shard.index << '/' << args.options.shard.count << ": "
            << stats.frames_total << " frames in " << stats.scenes_total << " scenes ("
            << stats.frames_written << " written, " << stats.frames_total - stats.frames_written
            << " already there) in " << Clock(stats.elapsed_s) << ", "
            << static_cast<int>(rate + 0.5) << " frames/s written -> " << args.options.out_dir
            << '\n';
  return kExitOk;
}

}  // namespace

Runner AddGenCommand(CLI::App& app, const Globals& globals) {
  auto args = std::make_shared<GenArgs>();
  CLI::App* cmd = app.add_subcommand("gen", kDescription);
  gen::GenOptions& o = args->options;
  cmd->add_option("input", o.input, kInputHelp)->required();
  cmd->add_option("--frames", o.frames, "frames of the whole dataset (all shards together)")
      ->required();
  cmd->add_option("--out", o.out_dir, "output directory (BOP layout)")->required();
  cmd->add_option("--shard", args->shard,
                  "I/N: write only BOP scenes with scene_id % N == I; the N shards together "
                  "write exactly the files of one run (default: the task of a Slurm job array, "
                  "else 0/1)")
      ->capture_default_str()
      ->each([args](const std::string&) { args->shard_given = true; });
  AddSeedOption(cmd, &args->seed,
                  "seed of every random draw (default: the scene's seed; 0 for a generator)")
      ->each([args](const std::string&) { args->seed_given = true; });
  cmd->add_option("--png-level", o.png_level,
                  "zlib level of rgb and depth PNGs: 0 stores (fastest, largest) .. 9")
      ->capture_default_str();
  cmd->add_option("--scene-frames", o.frames_per_scene,
                  "frames per BOP scene (keep it the same for every shard and rerun)")
      ->capture_default_str();
  cmd->add_option("--split", o.split, "split folder name")->capture_default_str();
  cmd->add_option("--workers", o.workers, "encoding and writing threads")->capture_default_str();
  cmd->footer(
      "A scene file's objects are settled once and seen from views drawn around the table\n"
      "(or the objects on the ground), one per frame; its steps and expectations are not\n"
      "run. Output: DIR/camera.json, DIR/models/, DIR/<split>/<scene_id>/ with\n"
      "scene_camera.json, scene_gt.json, scene_gt_info.json, rgb/, depth/ (uint16 mm),\n"
      "mask_visib/ (BOP), and scene_facts.json (true facts with stability, visibility).\n"
      "A rerun with the same arguments skips finished scenes and frames, so a killed job\n"
      "resumes. Exit status: 0 done, 2 bad input (one line on stderr).");
  return [args, cmd, &globals]() -> int {
    if (!cmd->parsed()) return -1;
    return Gen(*args, globals.catalog_path);
  };
}

}  // namespace scenecheck::cli
