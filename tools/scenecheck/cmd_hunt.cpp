// `scenecheck hunt`: draw scenes from a grammar, find where the KB's belief departs from
// the truth, shrink each new kind of failure to a small scene and keep it.

#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "scenecheck/harness/hunt.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::cli {
namespace {

struct HuntArgs {
  std::string json;
  ShardArgs shard;
  harness::HuntOptions options;
};

int RunHunt(const HuntArgs& args, const Globals& globals) {
  if (args.options.out_dir.empty()) throw std::invalid_argument("hunt: --out DIR is required");
  if (!args.json.empty()) perception::CheckOutputFile(args.json);
  const sim::Catalog catalog = sim::Catalog::Load(globals.catalog_path);
  harness::HuntOptions options = args.options;
  ResolveShard(args.shard, "hunt", &options.shard_index, &options.shard_count);
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  if (terminal) {
    options.on_progress = [&](int scenes, int signatures) {
      std::cerr << "\rhunt: " << scenes << " scenes, " << signatures << " failure signatures"
                << std::flush;
    };
  }
  const harness::HuntReport report = harness::Hunt(catalog, options);
  if (terminal) std::cerr << "\n";
  std::cout << "hunt: " << report.scenes << " scenes of the " << options.grammar
            << " grammar in " << std::fixed << std::setprecision(0) << report.elapsed_s
            << " s, seed " << options.seed << "; a scene fails when a fact is wrong at its last "
            << "frame, " << options.settle_frames + 5 << " frames after its last action\n"
            << std::left << std::setw(58) << "signature" << std::right << std::setw(6) << "seen"
            << std::setw(9) << "objects" << std::setw(7) << "steps" << std::setw(10) << "first s"
            << "\n";
  for (const harness::HuntFinding& f : report.findings) {
    std::cout << std::left << std::setw(58) << f.signature << std::right << std::setw(6)
              << f.times_seen << std::setw(9) << f.shrunk.objects.size() << std::setw(7)
              << f.shrunk.steps.size() << std::setw(10) << std::setprecision(1) << f.first_found_s
              << "\n";
  }
  std::cout << "scenes in " << options.out_dir << "/<signature>/scene.yaml, summary in "
            << options.out_dir << "/summary.json\n";
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(report));
  return report.findings.empty() ? kExitOk : kExitCheckFailed;
}

}  // namespace

Runner AddHuntCommand(CLI::App& app, const Globals& globals) {
  auto args = std::make_shared<HuntArgs>();
  CLI::App* cmd = app.add_subcommand(
      "hunt", "search generated scenes for beliefs that depart from the truth; shrink and keep them");
  cmd->add_option("--budget", args->options.budget_s, "seconds to keep drawing scenes")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--scenes", args->options.max_scenes,
                  "stop after this many scenes (same seed and count: the same findings)")
      ->check(CLI::NonNegativeNumber);
  AddSeedOption(cmd, &args->options.seed, "seed of the drawn scenes");
  cmd->add_option("--grammar", args->options.grammar, "broad (bridges, plates, ...) or paper")
      ->check(CLI::IsMember({"broad", "paper"}));
  cmd->add_flag("!--no-shrink", args->options.shrink, "keep found scenes as drawn");
  AddJobsOption(cmd, &args->options.jobs,
                "threads that draw and run scenes ahead (shrinking runs on one)");
  cmd->add_option("--out", args->options.out_dir, "folder for the found scenes")->required();
  cmd->add_option("--json", args->json, "write the findings as JSON to this file");
  AddSetOption(cmd, &args->options.settings);
  AddStackOptions(cmd, globals);
  AddShardOption(cmd, &args->shard, "the drawn scenes");
  return [args, cmd, &globals]() -> int {
    if (!cmd->parsed()) return -1;
    return RunHunt(*args, globals);
  };
}

}  // namespace scenecheck::cli
