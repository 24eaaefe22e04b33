// `scenecheck eval <experiment>`: the paper's experiments and the stability sweep, run
// in simulation through the whole stack. Each experiment is a subcommand of `eval`.

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "output_folder.h"
#include "scenecheck/harness/html_report.h"
#include "scenecheck/harness/eval.h"
#include "scenecheck/harness/eval_segmentation.h"
#include "scenecheck/harness/interpret.h"
#include "scenecheck/harness/mutants.h"
#include "scenecheck/harness/report.h"
#include "scenecheck/sim/catalog.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::cli {
namespace {

// What an eval subcommand's options fill: the experiment's own options (the command line
// binds to their fields, so their defaults are the one source of the defaults) and --json.
template <typename Options>
struct EvalArgs {
  std::string json;
  std::string report_dir;  ///< `--report DIR` (eval relations)
  ShardArgs shard;         ///< `--shard I/N` (eval relations)
  Options options;
};

int RunStability(const EvalArgs<harness::StabilityEvalOptions>& args, const Globals& globals) {
  if (!args.json.empty()) perception::CheckOutputFile(args.json);
  const sim::Catalog catalog = sim::Catalog::Load(globals.catalog_path);
  harness::StabilityEvalOptions options = args.options;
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
              << (c.oracle_consistent ? ""
                                      : "  (oracle: simulation and centre-of-mass test differ)")
              << "\n";
  };
  const harness::StabilityReport report = harness::EvalStability(catalog, options);
  const int out = report.outside_band(), out_agree = report.outside_band_agree();
  const double all_pct = report.cases.empty()
                             ? 0.0
                             : 100.0 * report.agree() / static_cast<double>(report.cases.size());
  std::cout << std::setprecision(1) << "agreement over all cases: " << report.agree() << " of "
            << report.cases.size() << " (" << all_pct << "%); outside the +-"
            << 1000.0 * options.band_m << " mm band " << out_agree << " of " << out << " ("
            << (out > 0 ? 100.0 * out_agree / out : 0.0)
            << "%), threshold stable >= " << std::setprecision(2) << report.threshold << "\n";
  std::cout << "agreement outside the band by threshold:";
  for (const auto& [t, a] : report.threshold_sweep) {
    std::cout << ' ' << std::setprecision(2) << t << ':' << std::setprecision(0) << 100.0 * a
              << '%';
  }
  std::cout << "\n";
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(report));
  return out > 0 && out_agree >= 0.98 * out ? kExitOk : kExitCheckFailed;
}

int RunConsistency(const EvalArgs<harness::ConsistencyEvalOptions>& args, const Globals& globals) {
  if (!args.json.empty()) perception::CheckOutputFile(args.json);
  const sim::Catalog catalog = sim::Catalog::Load(globals.catalog_path);
  harness::ConsistencyEvalOptions options = args.options;
  options.on_trial = [](const harness::ConsistencyTrial& t) {
    std::cout << std::left << std::setw(14) << t.criterion << " trial " << std::setw(3) << t.trial
              << (t.passed ? "passed" : "FAILED") << std::right << std::fixed
              << std::setprecision(0) << "  agreement " << 100.0 * t.agreement << '%';
    if (!t.expectations_held) std::cout << "  (expectations failed)";
    const harness::ObjectTally& o = t.objects;
    if (o.ghosts > 0) std::cout << "  ghosts " << o.ghosts;
    if (o.duplicates > 0) std::cout << "  duplicates " << o.duplicates;
    if (o.missing > 0) std::cout << "  missing objects " << o.missing;
    if (o.type_right < o.matched) std::cout << "  wrong types " << o.matched - o.type_right;
    for (const auto& m : t.missing) std::cout << "  missing " << m;
    for (const auto& u : t.unexpected) std::cout << "  unexpected " << u;
    for (const auto& f : t.failures) std::cout << "  [" << f << "]";
    std::cout << "\n";
  };
  const harness::ConsistencyReport report = harness::EvalConsistency(catalog, options);
  std::cout << "\nprotocol: seed " << options.seed << ", " << options.trials
            << " trials per criterion; a trial passes when its expectations hold, no action "
               "fails unexpectedly, and at each check frame (the last of each step an "
               "expectation follows) belief equals truth: facts, objects, types\n";
  std::cout << "consistency of the world model (paper Fig. 10)\n"
            << std::left << std::setw(14) << "criterion" << std::right << std::setw(8) << "trials"
            << std::setw(8) << "passed" << std::setw(9) << "success"
            << "\n";
  bool all = true;
  for (const auto& [name, n, passed] : report.Summary()) {
    std::cout << std::left << std::setw(14) << name << std::right << std::setw(8) << n
              << std::setw(8) << passed << std::setw(8) << std::fixed << std::setprecision(0)
              << 100.0 * passed / n << "%\n";
    all = all && passed == n;
  }
  const std::vector<int> h = report.AgreementHistogram();
  std::cout << "trials by least fact agreement at a check frame: 100% " << h[0] << ", 90-99% "
            << h[1] << ", 75-89% " << h[2] << ", under 75% " << h[3] << "\n";
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(report));
  return all ? kExitOk : kExitCheckFailed;
}

int RunRelations(const EvalArgs<harness::RelationsEvalOptions>& args, const Globals& globals) {
  if (!args.json.empty()) perception::CheckOutputFile(args.json);
  const sim::Catalog catalog = sim::Catalog::Load(globals.catalog_path);
  harness::RelationsEvalOptions options = args.options;
  ResolveShard(args.shard, "eval relations", &options.shard_index, &options.shard_count);
  OutputFolder report_dir(args.report_dir, "index.html");
  options.on_scene = [](int i, const std::string& kind, const std::vector<std::string>& missing,
                        const std::vector<std::string>& unexpected) {
    std::cout << "scene " << std::setw(3) << i << " (" << kind << ")";
    if (missing.empty() && unexpected.empty()) std::cout << "  all facts agree";
    for (const auto& m : missing) std::cout << "  missing " << m;
    for (const auto& u : unexpected) std::cout << "  unexpected " << u;
    std::cout << "\n";
  };
  const harness::RelationsReport report = harness::EvalRelations(catalog, options);
  const std::string& looks = report.options.looks;  // resolved by EvalRelations
  std::cout << "\nprotocol: " << report.scenes << " scenes (" << options.mix << " mix, " << looks
            << " looks";
  if (options.shard_count > 1) {
    std::cout << "; shard " << options.shard_index << '/' << options.shard_count << " of "
              << options.scenes;
  }
  std::cout << "), seed "
            << options.seed << "; frames " << options.settle_frames + 1 << "-" << options.frames
            << " of each scored (the KB settles for " << options.settle_frames
            << "); a draw is replaced when an object is under "
            << 100.0 * options.min_visible_fraction << "% visible in colour ("
            << report.redrawn_colour << " replaced) or under " << options.min_depth_points
            << " depth readings (" << report.redrawn_depth << " replaced); " << report.boundary_near
            << " near frame-facts within " << options.near_band_m * 1000.0
            << " mm of eq. 9's bound scored apart\n";
  auto f_of = [](const std::vector<std::pair<std::string, harness::PredicateScore>>& t,
                 const std::string& name) {
    for (const auto& [n, s] : t) {
      if (n == name) return 100.0 * s.f1();
    }
    return 100.0;
  };
  std::cout << "spatial relations (paper Table 3), frame-facts of the scored frames\n"
            << std::left << std::setw(11) << "predicate" << std::right << std::setw(7) << "tp"
            << std::setw(6) << "fp" << std::setw(6) << "fn" << std::setw(11) << "precision"
            << std::setw(9) << "recall" << std::setw(8) << "F" << std::setw(12) << "F +band"
            << std::setw(14) << "F 1st draw" << std::setw(16) << "F 1st +band"
            << "\n";
  bool all = true;
  for (const auto& [name, s] : report.accepted.predicates) {
    std::cout << std::left << std::setw(11) << name << std::right << std::setw(7) << s.tp
              << std::setw(6) << s.fp << std::setw(6) << s.fn << std::fixed << std::setprecision(1)
              << std::setw(10) << 100.0 * s.precision() << '%' << std::setw(8) << 100.0 * s.recall()
              << '%' << std::setw(7) << 100.0 * s.f1() << '%' << std::setw(11)
              << f_of(report.accepted.with_boundary, name) << '%' << std::setw(13)
              << f_of(report.first_draw.predicates, name) << '%' << std::setw(15)
              << f_of(report.first_draw.with_boundary, name) << "%\n";
    all = all && s.f1() >= 0.99;
  }
  auto objects = [](const char* what, const harness::RelationsTable& t) {
    const harness::ObjectTally& o = t.objects;
    std::cout << std::left << std::setw(12) << what << std::right << o.truth << " true, "
              << o.matched << " believed, " << o.missing << " missing, " << o.ghosts << " ghosts, "
              << o.duplicates << " duplicates; type right " << std::setprecision(1)
              << 100.0 * o.typed_accuracy() << "%, colour right "
              << (o.matched > 0 ? 100.0 * o.colour_right / o.matched : 100.0)
              << "%; identity switches " << t.identity_switches << "\n";
  };
  std::cout << "objects over the scored frames (object-frames)\n";
  objects("kept draws", report.accepted);
  objects("first draws", report.first_draw);
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(report));
  if (!args.report_dir.empty()) {
    harness::WriteRelationsReport(report_dir.staging(), report);
    report_dir.Commit();
    std::cout << "report: " << args.report_dir << "/index.html\n";
  }
  return all ? kExitOk : kExitCheckFailed;
}

void PrintConfusion(const char* title, const harness::ConfusionMatrix& m) {
  std::size_t w = 10;
  for (const auto& c : m.classes) w = std::max(w, c.size() + 1);
  std::cout << "\n" << title << " (rows: truth; columns: found)\n" << std::setw(w) << "";
  for (const auto& c : m.classes) std::cout << std::setw(w) << c;
  std::cout << std::setw(w) << "not_found" << std::setw(w) << "precision" << std::setw(w)
            << "recall"
            << "\n";
  for (std::size_t r = 0; r < m.classes.size(); ++r) {
    if (m.trials[r] == 0) continue;  // found, never shown
    std::cout << std::setw(w) << m.classes[r];
    for (int n : m.counts[r]) std::cout << std::setw(w) << n;
    std::cout << std::fixed << std::setprecision(1) << std::setw(w - 1) << 100.0 * m.Precision(r)
              << '%' << std::setw(w - 1) << 100.0 * m.Recall(r) << "%\n";
  }
  std::cout << std::fixed << std::setprecision(1) << "overall precision " << 100.0 * m.Precision()
            << "%, recall " << 100.0 * m.Recall() << "%\n";
}

int RunRecognition(const EvalArgs<harness::RecognitionEvalOptions>& args, const Globals& globals) {
  if (!args.json.empty()) perception::CheckOutputFile(args.json);
  const sim::Catalog catalog = sim::Catalog::Load(globals.catalog_path);
  harness::RecognitionEvalOptions options = args.options;
  options.on_trial = [](const harness::RecognitionTrial& t) {
    std::cout << std::left << std::setw(13) << t.truth << " trial " << std::setw(3) << t.trial
              << std::setw(7) << (t.on_ground ? "ground" : "table") << std::right << std::fixed
              << std::setprecision(2) << " d " << t.xyz_m.head<2>().norm() << " m  LINE-MOD:";
    for (const auto& f : t.linemod) std::cout << ' ' << f;
    std::cout << "  LINE-MOD&HS:";
    for (const auto& f : t.linemod_hs) std::cout << ' ' << f;
    if (t.location_error_m >= 0.0) {
      std::cout << "  location error " << std::setprecision(1) << 1000.0 * t.location_error_m
                << " mm";
    }
    std::cout << "\n";
  };
  const harness::RecognitionReport report = harness::EvalRecognition(catalog, options);
  std::cout << "\nrecognition, " << options.trials << " configurations per object, light "
            << report.light << ", " << report.templates << " templates, " << std::fixed
            << std::setprecision(1) << report.mean_detect_ms
            << " ms per frame (segmentation + recognition)\n";
  PrintConfusion("LINE-MOD (paper Table 1)", report.linemod);
  PrintConfusion("LINE-MOD&HS (paper Table 2)", report.linemod_hs);
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(report));
  const bool goal = report.linemod_hs.Precision() >= 0.99 && report.linemod_hs.Recall() >= 0.99;
  return goal ? kExitOk : kExitCheckFailed;
}

int RunMutants(const EvalArgs<harness::MutantsOptions>& args, const Globals& globals) {
  if (!args.json.empty()) perception::CheckOutputFile(args.json);
  const sim::Catalog catalog = sim::Catalog::Load(globals.catalog_path);
  harness::MutantsOptions options = args.options;
  std::cout << "mutants: each breaks one rule with a --set; killed when a drawn scene ("
            << options.grammar << " grammar, seed " << options.seed
            << ") fails with it and passes without it\n";
  std::cout << std::left << std::setw(24) << "mutant" << std::setw(38) << "set" << std::right
            << std::setw(8) << "killed" << std::setw(8) << "scenes" << std::setw(9) << "s"
            << "  signature\n";
  const harness::MutantsReport report =
      harness::EvalMutants(catalog, options, [](const harness::MutantResult& r) {
        std::cout << std::left << std::setw(24) << r.mutant.name << std::setw(38) << r.mutant.set
                  << std::right << std::setw(8) << (r.killed ? "yes" : "no") << std::setw(8)
                  << r.scenes << std::setw(9) << std::fixed << std::setprecision(0) << r.seconds
                  << "  " << r.signature << std::endl;
      });
  int killed = 0;
  for (const auto& r : report.mutants) killed += r.killed ? 1 : 0;
  std::cout << "mutation score " << killed << " of " << report.mutants.size() << " (" << std::fixed
            << std::setprecision(1) << 100.0 * report.score() << "%)\n";
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(report));
  return report.score() >= 0.9 ? kExitOk : kExitCheckFailed;
}

struct SegmentationArgs : EvalArgs<harness::SegmentationEvalOptions> {
  RangeArgs range;
};

int RunSegmentation(const SegmentationArgs& in, const Globals& globals) {
  if (!in.json.empty()) perception::CheckOutputFile(in.json);
  SegmentationArgs args = in;
  ResolveRange(in.range, &args.options.min_range_m, &args.options.max_range_m);
  args.options.recognition = !globals.no_recognition;
  std::cout << "segmentation against labels (objects found: best segment >= 50 % of the "
               "object and >= 50 % it)\n";
  auto pct = [](int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; };
  const harness::SegmentationReport report =
      harness::EvalSegmentation(args.options, [&](const harness::SegmentationScene& s) {
        std::cout << std::left << std::setw(28) << std::filesystem::path(s.file).filename().string()
                  << std::right << std::fixed << std::setprecision(2) << " objects " << s.objects
                  << " found " << s.found << " over " << s.over << " under " << s.under
                  << " segments " << s.segments << " spurious " << s.spurious << " share "
                  << s.mean_share << "  camera "
                  << (s.pose_found ? std::to_string(s.drop_m).substr(0, 4) + " m above the " +
                                         (s.support_is_floor ? "floor" : "table")
                                   : std::string("pose not found"));
        if (args.options.facts && s.pose_found) {
          const int wrong =
              s.on.fp + s.on.fn + s.on_table.fp + s.on_table.fn + s.clear.fp + s.clear.fn;
          std::cout << "  facts " << (wrong == 0 ? "agree" : std::to_string(wrong) + " wrong");
        }
        std::cout << "\n";
      });
  std::cout << std::fixed << std::setprecision(1) << "objects found " << report.found() << " of "
            << report.objects() << " (" << pct(report.found(), report.objects())
            << "%); over-segmented " << report.over() << " ("
            << pct(report.over(), report.objects()) << "%); under-segmented segments "
            << report.under() << "; spurious " << report.spurious() << " of " << report.segments()
            << " segments (" << pct(report.spurious(), report.segments()) << "%)\n";
  bool facts_ok = true;
  if (args.options.facts) {
    std::cout << "facts of the KB (each frame given " << harness::kSingleFrameRepeat
              << " times) against the labelled objects'\npredicate       tp    fp    fn       F\n";
    for (const auto& [name, c] :
         {std::make_pair("on", report.on()), std::make_pair("on_table", report.on_table()),
          std::make_pair("clear", report.clear())}) {
      std::cout << std::left << std::setw(12) << name << std::right << std::setw(6) << c.tp
                << std::setw(6) << c.fp << std::setw(6) << c.fn << std::setw(7)
                << std::setprecision(1) << 100.0 * c.F() << "%\n";
      facts_ok = facts_ok && c.F() >= 0.95;
    }
  }
  if (!args.json.empty()) perception::WriteOutputFile(args.json, harness::ToJson(report));
  const bool ok = facts_ok && report.found() >= 0.95 * report.objects() &&
                  report.spurious() <= 0.05 * report.segments();
  return ok ? kExitOk : kExitCheckFailed;
}

// eval stability: its options into *stability.
CLI::App* AddStabilityOptions(CLI::App* eval, EvalArgs<harness::StabilityEvalOptions>* stability) {
  CLI::App* st = eval->add_subcommand(
      "stability", "injected offsets of a top object: predicted stable vs what the physics did");
  st->add_option("--json", stability->json, "write the report as JSON to this file");
  AddSetOption(st, &stability->options.settings);
  st->add_option("--offsets", stability->options.offsets_per_axis, "offsets per axis and pair")
      ->check(CLI::Range(2, 200));
  st->add_option("--frames", stability->options.frames, "frames observed per case")
      ->check(CLI::Range(1, 100));
  AddJobsOption(st, &stability->options.jobs,
                "cases run at once, one thread each; the report is the same for any number");
  return st;
}

// eval consistency: its options into *consistency.
CLI::App* AddConsistencyOptions(CLI::App* eval, EvalArgs<harness::ConsistencyEvalOptions>* consistency) {
  CLI::App* co = eval->add_subcommand(
      "consistency", "the paper's Fig. 10: the KB under added, removed, carried, unseen objects");
  co->add_option("--json", consistency->json, "write the report as JSON to this file");
  AddSetOption(co, &consistency->options.settings);
  co->add_option("--trials", consistency->options.trials, "trials per criterion")
      ->check(CLI::Range(1, 1000));
  AddSeedOption(co, &consistency->options.seed, "seed of the generated scenarios");
  co->add_option("--out", consistency->options.out_dir,
                 "write each trial's frames, overlays and report into DIR/<criterion>_<trial>/");
  co->add_option("--criteria", consistency->options.criteria,
                 "criteria to run (unknown added removed manipulation out_of_view touching)")
      ->check(CLI::IsMember(harness::ConsistencyCriteria()));
  AddJobsOption(co, &consistency->options.jobs,
                "trials run at once, one thread each; the report is the same for any number");
  return co;
}

// eval relations: its options into *relations.
CLI::App* AddRelationsOptions(CLI::App* eval, EvalArgs<harness::RelationsEvalOptions>* relations) {
  CLI::App* re = eval->add_subcommand(
      "relations", "the paper's Table 3: precision, recall and F of each spatial predicate");
  re->add_option("--json", relations->json, "write the report as JSON to this file");
  AddShardOption(re, &relations->shard, "the scenes");
  re->add_option("--report", relations->report_dir,
                 "write the tables and every scene's wrong facts as DIR/index.html");
  AddSetOption(re, &relations->options.settings);
  re->add_option("--scenes", relations->options.scenes, "generated scenes (thirds: on, near, none)")
      ->check(CLI::Range(3, 100000));
  AddSeedOption(re, &relations->options.seed, "seed of the generated scenes");
  re->add_option("--frames", relations->options.frames, "frames observed per scene")
      ->check(CLI::Range(1, 1000));
  re->add_option("--only", relations->options.only,
                 "run only scene N of the set (as numbered in the output), to reproduce it")
      ->check(CLI::NonNegativeNumber);
  re->add_option("--mix", relations->options.mix,
                 "paper (towers, near pairs, free objects) or broad (the scene grammar: bridges, "
                 "pyramids, plates, mixed known/unknown, unknown solids, free objects)")
      ->check(CLI::IsMember({"paper", "broad"}));
  re->add_option("--looks", relations->options.looks,
                 "plain (flat colours) or real (textured table and floor, walls, printed boxes, "
                 "gloss, a drawn light direction); default plain for the paper mix, real for broad")
      ->check(CLI::IsMember({"plain", "real"}));
  re->add_option("--settle-frames", relations->options.settle_frames,
                 "frames the KB is given before every later frame is scored")
      ->check(CLI::Range(0, 999));
  re->add_option("--min-visible", relations->options.min_visible_fraction,
                 "draw a scene again when an object shows less than this share of its "
                 "silhouette in colour (BOP visib_fract; 0 with --min-depth-points 0 keeps "
                 "every draw)")
      ->check(CLI::Range(0.0, 1.0));
  re->add_option("--min-depth-points", relations->options.min_depth_points,
                 "... or fewer than this many pixels with a depth reading (BOP px_count_valid)")
      ->check(CLI::Range(0, 1000000));
  re->add_option("--out", relations->options.out_dir,
                 "write each scene's frames, overlays and report into DIR/<kind>_<index>/");
  AddJobsOption(re, &relations->options.jobs,
                "scenes run at once, one thread each; the report is the same for any number");
  return re;
}

// eval recognition: its options into *recognition.
CLI::App* AddRecognitionOptions(CLI::App* eval, EvalArgs<harness::RecognitionEvalOptions>* recognition) {
  CLI::App* rc = eval->add_subcommand(
      "recognition", "the paper's Tables 1-2: LINE-MOD and LINE-MOD&HS confusion matrices");
  rc->add_option("--json", recognition->json, "write the report as JSON to this file");
  AddSetOption(rc, &recognition->options.settings);
  rc->add_option("--trials", recognition->options.trials, "configurations per object")
      ->check(CLI::Range(1, 1000));
  AddSeedOption(rc, &recognition->options.seed, "seed of the configurations");
  rc->add_option("--light", recognition->options.light, "illumination: normal, dim or warm")
      ->check(CLI::IsMember(harness::RecognitionLights()));
  rc->add_option("--types", recognition->options.types,
                 "objects to show (default: the paper's seven, then the blocks)");
  AddJobsOption(rc, &recognition->options.jobs,
                "trials run at once, one thread each; the tables are the same for any number");
  return rc;
}

// eval mutants: its options into *mutants.
CLI::App* AddMutantsOptions(CLI::App* eval, EvalArgs<harness::MutantsOptions>* mutants) {
  CLI::App* mu = eval->add_subcommand(
      "mutants", "mutation score: does the hunt find each of a fixed list of broken stacks?");
  mu->add_option("--json", mutants->json, "write the score and each mutant as JSON to this file");
  mu->add_option("--budget-each", mutants->options.budget_each_s, "seconds of hunting per mutant")
      ->check(CLI::PositiveNumber);
  mu->add_option("--scenes-each", mutants->options.scenes_each,
                 "try exactly this many drawn scenes per mutant instead (reproducible)")
      ->check(CLI::NonNegativeNumber);
  AddSeedOption(mu, &mutants->options.seed, "seed of the drawn scenes");
  AddJobsOption(mu, &mutants->options.jobs,
                "mutants hunted at once, one thread each (with --scenes-each, the same report "
                "for any number)");
  mu->add_option("--grammar", mutants->options.grammar, "broad or paper")
      ->check(CLI::IsMember({"broad", "paper"}));
  mu->add_option("--only", mutants->options.only, "run only these mutants (by name)");
  mu->add_option("--out", mutants->options.out_dir,
                 "write each killing scene to DIR/<mutant>/scene.yaml");
  return mu;
}

// eval segmentation: its options into *segmentation.
CLI::App* AddSegmentationOptions(CLI::App* eval, SegmentationArgs* segmentation) {
  CLI::App* sg = eval->add_subcommand(
      "segmentation", "segments of labelled recordings (PCD, mOSD labels) scored per object");
  sg->add_option("path", segmentation->options.path, "a labelled PCD file or a folder of them")
      ->required();
  sg->add_option("--json", segmentation->json, "write the report as JSON to this file");
  AddSetOption(sg, &segmentation->options.settings);
  AddRangeOptions(sg, &segmentation->range);
  sg->add_flag(
      "--no-facts", [segmentation](std::int64_t) { segmentation->options.facts = false; },
      "score the segments only, not the stack's facts");
  sg->add_option("--out", segmentation->options.out_dir,
                 "write DIR/<file>.png per scene: segments in colour, labelled outlines in white");
  AddJobsOption(sg, &segmentation->options.jobs,
                "recordings scored at once, one thread each; the same report for any number");
  sg->add_flag("--merge-parts", segmentation->options.merge_parts,
               "score whole objects: the labelled parts of one object (10k..10k+9) as one");
  sg->add_option("--camera-height", segmentation->options.camera_height_m,
                 "the camera's height above the floor (m), when known")
      ->check(CLI::NonNegativeNumber);
  return sg;
}

}  // namespace

Runner AddEvalCommand(CLI::App& app, const Globals& globals) {
  CLI::App* eval = app.add_subcommand("eval", "the paper's experiments and sweeps, in simulation");
  eval->require_subcommand(1);

  auto stability = std::make_shared<EvalArgs<harness::StabilityEvalOptions>>();
  CLI::App* st = AddStabilityOptions(eval, stability.get());
  auto consistency = std::make_shared<EvalArgs<harness::ConsistencyEvalOptions>>();
  CLI::App* co = AddConsistencyOptions(eval, consistency.get());
  auto relations = std::make_shared<EvalArgs<harness::RelationsEvalOptions>>();
  CLI::App* re = AddRelationsOptions(eval, relations.get());
  auto recognition = std::make_shared<EvalArgs<harness::RecognitionEvalOptions>>();
  CLI::App* rc = AddRecognitionOptions(eval, recognition.get());
  auto mutants = std::make_shared<EvalArgs<harness::MutantsOptions>>();
  CLI::App* mu = AddMutantsOptions(eval, mutants.get());
  auto segmentation = std::make_shared<SegmentationArgs>();
  CLI::App* sg = AddSegmentationOptions(eval, segmentation.get());
  for (CLI::App* runs_a_stack : {st, co, re, sg}) AddStackOptions(runs_a_stack, globals);
  const Runner realism = AddRealismOptions(eval);

  return [=, &globals]() -> int {
    if (const int status = realism(); status >= 0) return status;
    if (sg->parsed()) return RunSegmentation(*segmentation, globals);
    if (mu->parsed()) return RunMutants(*mutants, globals);
    if (rc->parsed()) return RunRecognition(*recognition, globals);
    if (re->parsed()) return RunRelations(*relations, globals);
    if (st->parsed()) return RunStability(*stability, globals);
    if (co->parsed()) return RunConsistency(*consistency, globals);
    return -1;
  };
}

}  // namespace scenecheck::cli
