// `scenecheck train [--cache DIR] [--force]`: build or refresh the LINE-MOD template cache
// from the catalog's meshes.

#include <unistd.h>

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "scenecheck/harness/training.h"
#include "scenecheck/sim/catalog.h"

namespace scenecheck::cli {
namespace {

struct TrainArgs {
  bool force = false;
  std::string cache_dir;
};

int RunTrain(const TrainArgs& args, const Globals& globals) {
  const sim::Catalog catalog = sim::Catalog::Load(globals.catalog_path);
  const std::string dir = !args.cache_dir.empty()    ? args.cache_dir
                          : !globals.cache_dir.empty() ? globals.cache_dir
                                                       : harness::DefaultCacheDir();
  // Writing the cache is what `train` is for: a folder it cannot write is bad input.
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir) || ::access(dir.c_str(), W_OK) != 0) {
    throw std::runtime_error(dir + ": cannot write the template cache there (" +
                             (ec ? ec.message() : std::string("not a writable folder")) + ")");
  }
  const harness::TrainingParams params;
  const harness::TrainedModel model = harness::LoadOrTrain(
      catalog, params, dir, args.force, {},
      [](const std::string& line) { std::cout << line << '\n'; });
  const perception::Recogniser& r = *model.recogniser;
  if (!model.from_cache && model.path.empty()) {
    throw std::runtime_error(dir + ": the template cache could not be written");
  }
  if (model.from_cache) {
    std::cout << "template cache is up to date: " << model.path << " (loaded in " << std::fixed
              << std::setprecision(2) << model.seconds << " s)\n";
  } else {
    std::cout << "trained " << r.num_templates() << " templates from " << model.views
              << " rendered views in " << std::fixed << std::setprecision(1) << model.seconds
              << " s" << (r.skipped() > 0 ? " (" + std::to_string(r.skipped()) + " views too small)" : "")
              << "\n"
              << (model.path.empty() ? std::string("template cache not written")
                                     : "template cache: " + model.path)
              << '\n';
  }
  for (const std::string& type : r.types()) {
    std::cout << "  " << std::left << std::setw(14) << type << std::right << std::setw(5)
              << r.num_templates(type) << " templates\n";
  }
  std::cout << "templates: " << r.num_templates() << '\n';
  return kExitOk;
}

}  // namespace

Runner AddTrainCommand(CLI::App& app, const Globals& globals) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand(
      "train", "build or refresh the LINE-MOD + H-S template cache from the catalog's meshes");
  cmd->add_flag("--force", args->force, "retrain even when the cache is up to date");
  cmd->add_option("--cache", args->cache_dir,
                  "cache folder (default $SCENECHECK_CACHE, $XDG_CACHE_HOME/scenecheck or "
                  "~/.cache/scenecheck)");
  return [=, &globals]() -> int {
    if (cmd->parsed()) return RunTrain(*args, globals);
    return -1;
  };
}

}  // namespace scenecheck::cli
