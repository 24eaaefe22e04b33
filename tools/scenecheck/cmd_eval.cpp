// `scenecheck eval <experiment>`: the paper's experiments and the stability sweep, run
// in simulation through the whole stack. Each experiment is a subcommand of `eval`.

#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "scenecheck/harness/eval.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/sim/catalog.h"

namespace scenecheck::cli {
namespace {

struct StabilityArgs {
  std::string json;
  int offsets = 13;
  int frames = 6;
};

int RunStability(const StabilityArgs& args, const Globals& globals) {
  if (!args.json.empty()) harness::CheckWritable(args.json);
  const sim::Catalog catalog = sim::Catalog::Load(globals.catalog_path);
  harness::StabilityEvalOptions options;
  options.offsets_per_axis = args.offsets;
  options.frames = args.frames;
  std::cout << "stability sweep: top offset from centred to 1.5 x the tipping point, "
            << "predicted (KB, eq. 8) vs physics (forward simulation)\n"
            << std::left << std::setw(24) << "pair" << std::setw(5) << "axis" << std::right
            << std::setw(10) << "offset mm" << std::setw(10) << "tip mm" << std::setw(11)
            << "stability" << std::setw(11) << "predicted" << std::setw(9) << "physics"
            << "\n";
  options.on_case = [](const harness::StabilityCase& c) {
    std::cout << std::left << std::setw(24) << c.pair << std::setw(5) << c.axis << std::right
              << std::fixed << std::setprecision(1) << std::setw(10) << 1000.0 * c.offset_m
              << std::setw(10) << 1000.0 * c.tipping_m << std::setprecision(2) << std::setw(11)
              << c.stability << std::setw(11)
              << (c.perceived_on ? (c.predicted_stable ? "stable" : "unstable") : "no on")
              << std::setw(9) << (c.physics_stable ? "stable" : "falls")
              << (c.agree() ? "" : (c.in_band ? "  differs (in band)" : "  DIFFERS"))
              << (c.oracle_consistent ? "" : "  (oracle: simulation and centre-of-mass test differ)")
              << "\n";
  };
  const harness::StabilityReport report = harness::EvalStability(catalog, options);
  const int out = report.outside_band(), out_agree = report.outside_band_agree();
  std::cout << std::setprecision(1) << "agreement: " << report.agree() << " of "
            << report.cases.size() << " cases; outside the +-5 mm band " << out_agree << " of "
            << out << " (" << (out > 0 ? 100.0 * out_agree / out : 0.0)
            << "%), threshold stable >= " << std::setprecision(2) << report.threshold << "\n";
  std::cout << "agreement outside the band by threshold:";
  for (const auto& [t, a] : report.threshold_sweep) {
    std::cout << ' ' << std::setprecision(2) << t << ':' << std::setprecision(0) << 100.0 * a
              << '%';
  }
  std::cout << "\n";
  if (!args.json.empty()) harness::WriteFileAtomic(args.json, harness::ToJson(report));
  return out > 0 && out_agree >= 0.98 * out ? kExitOk : kExitCheckFailed;
}

}  // namespace

Runner AddEvalCommand(CLI::App& app, const Globals& globals) {
  CLI::App* eval = app.add_subcommand("eval", "the paper's experiments and sweeps, in simulation");
  eval->require_subcommand(1);

  auto stability = std::make_shared<StabilityArgs>();
  CLI::App* st = eval->add_subcommand(
      "stability", "injected offsets of a top object: predicted stable vs what the physics did");
  st->add_option("--json", stability->json, "write the report as JSON to this file");
  st->add_option("--offsets", stability->offsets, "offsets per axis and pair")
      ->check(CLI::Range(2, 200));
  st->add_option("--frames", stability->frames, "frames observed per case")
      ->check(CLI::Range(1, 100));

  return [=, &globals]() -> int {
    if (st->parsed()) return RunStability(*stability, globals);
    return -1;
  };
}

}  // namespace scenecheck::cli
