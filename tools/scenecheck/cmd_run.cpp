// `scenecheck run SCENE.yaml`: run a scenario, print a compact trace, check its expects.

#include <algorithm>
#include <cstdio>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "output_folder.h"
#include "scenecheck/harness/html_report.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/harness/scenario.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/sim/scene.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::cli {
namespace {

void PrintFacts(const char* label, const std::vector<std::string>& facts) {
  std::cout << "    " << label;
  for (const auto& f : facts) std::cout << ' ' << f;
  std::cout << '\n';
}

struct RunArgs {
  std::string scene;
  std::string json;
  std::string out_dir;
  std::string report_dir;
  bool quiet = false;
  bool timing = false;
  int initial_frames = 0;
  std::vector<std::string> settings;
};

/// Each expectation, each failed action with the KB's state before it (eq. 1), the
/// result line and, with --timing, the mean time per frame of each stage.
void PrintSummary(const harness::RunResult& result, const sim::SceneDescription& scene,
                  bool timing) {
  double agreement = 0.0;
  for (const auto& f : result.frames) agreement += f.agreement;
  if (!result.frames.empty()) agreement /= static_cast<double>(result.frames.size());
  int held = 0;
  for (const auto& e : result.expects) {
    const sim::Expectation& spec = scene.expects[e.index];
    std::cout << "expect " << e.index + 1 << " (line " << e.line << ", "
              << (spec.at_end ? std::string("at end") : "after step " + std::to_string(e.after_step))
              << "): " << (e.ok ? "ok" : "FAILED");
    for (const auto& m : e.missing) std::cout << "  missing " << m;
    for (const auto& u : e.unexpected) std::cout << "  unexpected " << u;
    for (const auto& k : e.not_failed) std::cout << "  no " << k;
    std::cout << '\n';
    held += e.ok ? 1 : 0;
  }
  for (const auto& f : result.failures) {
    std::cout << "failure at step " << f.step << ": " << f.kind << " <= ";
    for (std::size_t i = 0; i < f.context.size(); ++i) {
      std::cout << (i ? " ^ " : "") << f.context[i];
    }
    std::cout << "  (" << f.detail << (f.expected ? "; expected" : "; NOT EXPECTED") << ")\n";
  }
  std::cout << "result: " << (result.ok ? "PASS" : "FAIL") << ", " << held << " of "
            << result.expects.size() << " expects hold, mean agreement with truth "
            << std::fixed << std::setprecision(1) << 100.0 * agreement << "% over "
            << result.frames.size() << " frames\n";
  if (timing) {
    std::cout << std::setprecision(2) << "timing (ms/frame): physics " << result.timing.physics_ms
              << ", render " << result.timing.render_ms << ", segment " << result.timing.segment_ms
              << ", recognise " << result.timing.recognise_ms << ", kb " << result.timing.kb_ms
              << ", stack " << result.timing.stack_ms << " (median "
              << result.timing.stack_median_ms << ", protocol " << result.timing.protocol_ms
              << ")\n";
  }
}

int Run(const RunArgs& args, const std::string& catalog_path) {
  const sim::Catalog catalog = sim::Catalog::Load(catalog_path);
  const sim::SceneDescription scene = sim::LoadScene(args.scene, catalog);
  if (!args.json.empty()) {
    perception::CheckOutputFile(args.json);  // fail before running, not after
  }
  std::cout << "scene " << scene.name << " (" << scene.path << "): " << scene.objects.size()
            << " objects, " << scene.steps.size() << " steps, camera " << scene.robot.camera
            << '\n';

  harness::RunOptions options;
  options.initial_frames = args.initial_frames;
  options.settings = args.settings;
  std::vector<harness::FrameRecord> kept;  // the last frame of the running step
  auto close_step = [&] {
    if (kept.empty()) return;
    PrintFacts("believed:", kept.back().believed);
    PrintFacts("truth:   ", kept.back().truth);
    kept.clear();
  };
  options.on_step = [&](int index, const sim::Step& step) {
    close_step();
    std::cout << "step " << index << '/' << scene.steps.size() << ": " << sim::ToString(step.kind);
    if (!step.object.empty()) std::cout << ' ' << step.object;
    if (!step.onto.empty()) std::cout << " onto " << step.onto;
    if (step.kind == sim::Step::Kind::kObserve) std::cout << ' ' << step.frames << " frames";
    std::cout << " (line " << step.line << ")\n";
  };
  options.on_frame = [&](const harness::FrameRecord& f) {
    if (!args.quiet) harness::PrintFrame(std::cout, f);
    kept.assign(1, f);
  };
  OutputFolder out(args.out_dir, "report.json");
  if (!args.out_dir.empty()) harness::RecordFramesTo(out.staging(), &options);
  OutputFolder report_dir(args.report_dir, "index.html");
  std::unique_ptr<harness::RunReport> report;
  if (!args.report_dir.empty()) {
    report = std::make_unique<harness::RunReport>(report_dir.staging(),
                                                  harness::ConfigFor(scene, args.settings).kb);
    report->Attach(&options);
  }
  const harness::RunResult result = harness::RunScenario(scene, catalog, options);
  close_step();

  PrintSummary(result, scene, args.timing);
  if (!args.json.empty() || !args.out_dir.empty()) {
    const std::string json = harness::RunResultToJson(result);
    if (!args.json.empty()) perception::WriteOutputFile(args.json, json);
    if (!args.out_dir.empty()) {
      perception::WriteOutputFile(out.staging() + "/report.json", json);
      out.Commit();
    }
  }
  if (report) {
    const auto t0 = std::chrono::steady_clock::now();
    report->Write(result, "scenecheck run " + scene.name);
    report_dir.Commit();
    const double page_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "report: " << args.report_dir << "/index.html (" << result.frames.size()
              << " frames; frame images " << std::setprecision(0) << report->images_ms()
              << " ms, page " << page_ms << " ms)\n";
  }
  return result.ok ? kExitOk : kExitCheckFailed;
}

}  // namespace

Runner AddRunCommand(CLI::App& app, const Globals& globals) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "run a scenario and check its expectations");
  cmd->add_option("scene", args->scene, "scene file (YAML)")->required();
  cmd->add_option("--json", args->json, "write the run as JSON to this file");
  cmd->add_option("--out", args->out_dir,
                  "write rgb/, depth/ (uint16 mm), instance/, overlay/ images per frame and "
                  "report.json into this folder");
  cmd->add_option("--report", args->report_dir,
                  "write a report to look at into this folder: index.html (opens from disk) "
                  "with each frame's overlay, the KB's map, confidences and facts over time");
  cmd->add_flag("--quiet", args->quiet, "no per-frame trace lines");
  cmd->add_flag("--timing", args->timing,
                "print mean ms per frame of each stage, and the stack's median");
  cmd->add_option("--initial-frames", args->initial_frames,
                  "frames observed before the first step")
      ->check(CLI::NonNegativeNumber);
  AddSetOption(cmd, &args->settings);
  AddStackOptions(cmd, globals);
  return [args, cmd, &globals]() -> int {
    if (!cmd->parsed()) return -1;
    return Run(*args, globals.catalog_path);
  };
}

}  // namespace scenecheck::cli
