// `scenecheck eval realism DIR`: simulated mOSD-like frames against real recordings of
// the same kind, side by side (harness/eval_realism.h).

#include <array>
#include <iomanip>
#include <map>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "scenecheck/harness/eval_realism.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::cli {
namespace {

struct RealismArgs {
  harness::RealismOptions options;
  std::string json;
};

const char* const kHueNames[harness::kHueBins] = {"red",     "orange", "yellow", "lime", "green",
                                                  "teal",    "cyan",   "azure",  "blue", "violet",
                                                  "magenta", "rose",   "grey"};

void PrintHues(const char* what, const std::array<long long, harness::kHueBins>& real,
               const std::array<long long, harness::kHueBins>& sim) {
  const auto r = harness::Shares(real), s = harness::Shares(sim);
  std::cout << "hue of " << what << " points (share %; intersection " << std::setprecision(2)
            << harness::Intersection(real, sim) << ")\n      ";
  for (const char* name : kHueNames) std::cout << std::setw(8) << name;
  std::cout << "\n" << std::setprecision(1);
  for (const auto& [side, shares] : {std::make_pair("real", r), std::make_pair("sim", s)}) {
    std::cout << std::left << std::setw(6) << side << std::right;
    for (double v : shares) std::cout << std::setw(8) << 100.0 * v;
    std::cout << "\n";
  }
}

// Per group of mOSD's learn set: the frames' labelled parts (objects), and the shares
// over- and under-segmented, real against simulated.
void PrintGroups(const harness::RealismReport& r) {
  struct Counts {
    int objects = 0, over = 0, under = 0;
  };
  std::map<std::string, std::array<Counts, 2>> groups;
  for (int side = 0; side < 2; ++side) {
    const harness::RealismSide& s = side == 0 ? r.real : r.sim;
    for (const harness::SegmentationScene& scene : s.segmentation.scenes) {
      const std::string group = harness::MosdGroupOf(scene.file);
      if (group.empty()) continue;
      Counts& c = groups[group][side];
      c.objects += scene.objects;
      c.over += scene.over;
      c.under += scene.under_objects;
    }
  }
  if (groups.empty()) return;
  auto pct = [](int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; };
  std::cout << "per group of the learn set (real / sim): labelled, over-segmented %, "
               "under-segmented %\n";
  // Boxes alone, apart and stacked, as a group of their own too.
  if (groups.count("boxes") && groups.count("stacked")) {
    for (int side = 0; side < 2; ++side) {
      Counts& c = groups["boxes+stacked"][side];
      for (const char* g : {"boxes", "stacked"}) {
        c.objects += groups[g][side].objects;
        c.over += groups[g][side].over;
        c.under += groups[g][side].under;
      }
    }
  }
  for (const char* name : {"boxes", "stacked", "occluded", "cylindric", "boxes+stacked"}) {
    const auto it = groups.find(name);
    if (it == groups.end()) continue;
    const Counts &a = it->second[0], &b = it->second[1];
    std::cout << "  " << std::left << std::setw(14) << name << std::right << std::setw(4)
              << a.objects << " / " << std::left << std::setw(4) << b.objects << std::right
              << std::setprecision(1) << std::setw(8) << pct(a.over, a.objects) << " / "
              << std::left << std::setw(6) << pct(b.over, b.objects) << std::right << std::setw(8)
              << pct(a.under, a.objects) << " / " << pct(b.under, b.objects) << "\n";
  }
}

int RunRealism(const RealismArgs& args) {
  if (!args.json.empty()) perception::CheckOutputFile(args.json);
  const harness::RealismReport r = harness::EvalRealism(args.options);
  std::cout << std::fixed << std::setprecision(2) << "realism: " << r.real_frames
            << " real frames (" << args.options.real_path << ") against "
            << r.sim.segmentation.scenes.size() << " simulated mOSD-like frames (seed "
            << args.options.seed << ", " << args.options.sensor << ", camera "
            << r.view.above_support_m << " m above the table, pitched " << std::setprecision(1)
            << r.view.pitch_deg << " deg down, the table's colour: the recordings' medians)\n";
  std::cout << std::left << std::setw(44) << "" << std::right << std::setw(9) << "real"
            << std::setw(9) << "sim"
            << "\n";
  auto row = [](const std::string& name, double real, double sim, int precision) {
    std::cout << std::left << std::setw(44) << name << std::right << std::setprecision(precision)
              << std::setw(9) << real << std::setw(9) << sim << "\n";
  };
  row("valid depth (% of the grid)", 100.0 * r.real.stats.ValidShare(),
      100.0 * r.sim.stats.ValidShare(), 1);
  for (std::size_t b = 0; b + 1 < harness::kNoiseBinEdgesM.size(); ++b) {
    std::ostringstream name;
    name << std::fixed << std::setprecision(2) << "depth noise (mm), table at "
         << harness::kNoiseBinEdgesM[b] << "-" << harness::kNoiseBinEdgesM[b + 1] << " m";
    row(name.str(), 1000.0 * r.real.stats.NoiseM(b), 1000.0 * r.sim.stats.NoiseM(b), 2);
  }
  const char* unit = args.options.merge_parts ? "objects" : "parts";
  row(std::string("segmentation: labelled ") + unit, r.real.segmentation.objects(),
      r.sim.segmentation.objects(), 0);
  row("  found (%)", 100.0 * r.real.found_share(), 100.0 * r.sim.found_share(), 1);
  row("  over-segmented (%)", 100.0 * r.real.over_share(), 100.0 * r.sim.over_share(), 1);
  row("  under-segmented (% in a segment with another)", 100.0 * r.real.under_share(),
      100.0 * r.sim.under_share(), 1);
  row("  spurious segments", r.real.segmentation.spurious(), r.sim.segmentation.spurious(), 0);
  PrintGroups(r);
  PrintHues("object", r.real.stats.object_hue, r.sim.stats.object_hue);
  PrintHues("table", r.real.stats.support_hue, r.sim.stats.support_hue);
  std::cout << std::setprecision(1) << "gap sim - real: over-segmented "
            << 100.0 * (r.sim.over_share() - r.real.over_share()) << " points, under-segmented "
            << 100.0 * (r.sim.under_share() - r.real.under_share()) << " points\n";
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(r));
  return kExitOk;
}

}  // namespace

std::function<int()> AddRealismOptions(CLI::App* eval) {
  auto args = std::make_shared<RealismArgs>();
  CLI::App* cmd =
      eval->add_subcommand("realism",
                           "simulated mOSD-like frames against labelled real recordings: image "
                           "statistics and segmentation, side by side");
  cmd->add_option("path", args->options.real_path, "a labelled PCD file or a folder of them")
      ->required();
  cmd->add_option("--scenes", args->options.sim_scenes, "simulated scenes")
      ->check(CLI::Range(1, 10000));
  AddSeedOption(cmd, &args->options.seed, "seed of the simulated scenes");
  cmd->add_option("--sensor", args->options.sensor, "camera preset of the simulated frames");
  cmd->add_flag("--merge-parts", args->options.merge_parts,
                "score whole objects: the labelled parts of one object (10k..10k+9) as one");
  cmd->add_option("--out", args->options.out_dir,
                  "write the simulated clouds as DIR/sim_<i>.pcd (labelled, cropped)");
  cmd->add_option("--json", args->json, "write the report as JSON to this file");
  AddSetOption(cmd, &args->options.settings);
  return [cmd, args]() { return cmd->parsed() ? RunRealism(*args) : -1; };
}

}  // namespace scenecheck::cli
