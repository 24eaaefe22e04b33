// `scenecheck interpret DIR`: perception + KB on recorded RGB-D frames, no simulator.

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "scenecheck/harness/interpret.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::cli {
namespace {

struct InterpretArgs {
  std::string dir;
  std::string json;
  bool quiet = false;
  bool no_recognition = false;
  RangeArgs range;
  double camera_height_m = 0.0;
  int repeat = 0;
  bool timing = false;
  std::string out_dir;
  std::vector<double> intrinsics;  // fx fy cx cy of a TUM recording
  double depth_factor = 5000.0;
  std::vector<std::string> settings;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Perception + KB per update of the KB, over every scene: median and mean, and the
// stages' medians.
void PrintTiming(const std::vector<harness::InterpretedScene>& scenes) {
  std::vector<double> seg, rec, kb, total;
  for (const harness::InterpretedScene& s : scenes) {
    for (std::size_t i = 0; i < s.segment_ms.size(); ++i) {
      seg.push_back(s.segment_ms[i]);
      rec.push_back(s.recognise_ms[i]);
      kb.push_back(s.kb_ms[i]);
      total.push_back(s.segment_ms[i] + s.recognise_ms[i] + s.kb_ms[i]);
    }
  }
  double mean = 0.0;
  for (double t : total) mean += t;
  if (!total.empty()) mean /= static_cast<double>(total.size());
  std::cout << std::fixed << std::setprecision(1) << "timing (ms per frame, " << total.size()
            << " updates): perception + KB median " << Median(total) << ", mean " << mean
            << "; medians: segment " << Median(seg) << ", recognise " << Median(rec) << ", kb "
            << Median(kb) << '\n';
}

int RunInterpret(const InterpretArgs& args) {
  if (!args.json.empty()) perception::CheckOutputFile(args.json);
  harness::InterpretOptions options;
  ResolveRange(args.range, &options.min_range_m, &options.max_range_m);
  options.recognition = !args.no_recognition;
  options.repeat = args.repeat;
  options.out_dir = args.out_dir;
  options.settings = args.settings;
  options.on_frame = [&](const std::string&, const harness::FrameRecord& f) {
    if (!args.quiet) harness::PrintFrame(std::cout, f);
  };
  std::vector<harness::InterpretedScene> scenes;
  bool agrees = true;
  // Readings the range left out, said rather than dropped silently.
  auto say_range = [&](const harness::InterpretedScene& s) {
    double worst = 0.0;
    for (double share : s.outside_range) worst = std::max(worst, share);
    if (worst <= 0.0) return;
    std::cout << "  " << std::fixed << std::setprecision(1) << 100.0 * worst
              << "% of a frame's readings (at most) lie outside the range " << std::setprecision(2)
              << options.min_range_m << "-" << options.max_range_m
              << " m and were ignored (--range, --sensor)\n";
  };
  const bool tum = harness::IsTumRecording(args.dir);
  if (tum || harness::IsPcdRecording(args.dir)) {
    std::cout << (tum ? "TUM RGB-D recording " : "PCD recording ") << args.dir << '\n';
    std::string note;
    if (tum) {
      harness::TumIntrinsics K;
      if (args.intrinsics.size() == 4) {
        K.fx = args.intrinsics[0];
        K.fy = args.intrinsics[1];
        K.cx = args.intrinsics[2];
        K.cy = args.intrinsics[3];
      }
      K.depth_factor = args.depth_factor;
      scenes.push_back(harness::InterpretTum(args.dir, options, K, args.camera_height_m, &note));
    } else {
      scenes.push_back(harness::InterpretPcd(args.dir, options, args.camera_height_m, &note));
    }
    std::cout << "  " << note << "\n";
    say_range(scenes.back());
    std::cout << "  believed:";
    if (!scenes.back().frames.empty()) {
      for (const auto& f : scenes.back().frames.back().believed) std::cout << ' ' << f;
    }
    std::cout << '\n';
    if (args.timing) PrintTiming(scenes);
    if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(scenes));
    return kExitOk;
  }
  const std::vector<std::string> dirs = harness::FindSceneFolders(args.dir);
  for (const std::string& dir : dirs) {
    std::cout << "scene folder " << dir << '\n';
    harness::InterpretOptions scene_options = options;
    if (!options.out_dir.empty() && dirs.size() > 1) {  // DIR/<scene folder>/ each
      scene_options.out_dir =
          (std::filesystem::path(options.out_dir) / std::filesystem::path(dir).filename()).string();
    }
    scenes.push_back(harness::InterpretScene(dir, scene_options));
    const harness::InterpretedScene& s = scenes.back();
    say_range(s);
    if (s.frames.empty()) continue;
    const harness::FrameRecord& last = s.frames.back();
    std::cout << "  believed:";
    for (const auto& f : last.believed) std::cout << ' ' << f;
    std::cout << '\n';
    if (s.has_truth) {
      double mean = 0.0;
      for (const auto& f : s.frames) mean += f.agreement;
      mean /= static_cast<double>(s.frames.size());
      std::cout << "  truth:   ";
      for (const auto& f : last.truth) std::cout << ' ' << f;
      std::cout << "\n  agreement with the recorded truth: last frame " << std::fixed
                << std::setprecision(1) << 100.0 * last.agreement << "%, mean " << 100.0 * mean
                << "% over " << s.frames.size() << " frames\n";
      agrees = agrees && last.missing.empty() && last.unexpected.empty();
    }
  }
  if (args.timing) PrintTiming(scenes);
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(scenes));
  return agrees ? kExitOk : kExitCheckFailed;
}

}  // namespace

Runner AddInterpretCommand(CLI::App& app, const Globals& globals) {
  auto args = std::make_shared<InterpretArgs>();
  CLI::App* cmd = app.add_subcommand(
      "interpret", "run perception + KB on recorded RGB-D frames (BOP layout), no simulator");
  cmd->add_option("dir", args->dir,
                  "scene folder (scene_camera.json, rgb/, depth/) or a folder of them; an "
                  "organised PCD file or a folder of them (one sequence); or a TUM RGB-D "
                  "folder (rgb.txt, depth.txt)")
      ->required();
  cmd->add_option("--json", args->json, "write believed facts and objects per frame as JSON");
  cmd->add_option("--out", args->out_dir,
                  "write DIR/overlay/NNNNNN.png (the KB's boxes) and DIR/map/NNNNNN.png (from "
                  "above) per frame");
  cmd->add_flag("--quiet", args->quiet, "no per-frame trace lines");
  cmd->add_flag("--timing", args->timing,
                "print perception + KB milliseconds per frame (median, mean, per stage)");
  cmd->add_flag("--no-recognition", args->no_recognition, "segmentation only");
  AddRangeOptions(cmd, &args->range);
  cmd->add_option("--camera-height", args->camera_height_m,
                  "PCD recordings: the camera's height above the floor (m), when known")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--intrinsics", args->intrinsics,
                  "TUM recordings: the camera's fx fy cx cy (px; default 525 525 319.5 239.5)")
      ->expected(4);
  cmd->add_option("--depth-factor", args->depth_factor,
                  "TUM recordings: depth PNG units per metre (default 5000)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--repeat", args->repeat,
                  "give the KB each frame N times, as N frames of a still scene (default: 10 "
                  "for a recording of one frame, else 1)")
      ->check(CLI::Range(1, 1000));
  AddSetOption(cmd, &args->settings);
  AddStackOptions(cmd, globals);
  return [args, cmd]() -> int {
    if (!cmd->parsed()) return -1;
    return RunInterpret(*args);
  };
}

}  // namespace scenecheck::cli
