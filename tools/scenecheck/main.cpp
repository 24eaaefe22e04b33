// The scenecheck command line (README "Subcommands").
// Exit status: 0 success / every check holds, 1 a check fails, 2 bad input.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "scenecheck/harness/stack.h"
#include "scenecheck/harness/training.h"
#include "scenecheck/perception/recognition.h"
#include "scenecheck/sim/catalog.h"

namespace {

/// An installed scenecheck (bin/scenecheck beside share/scenecheck/) reads the installed
/// catalog and camera presets unless $SCENECHECK_MESHES or $SCENECHECK_CAMERAS say
/// otherwise; a build in the source tree reads the tree's.
void UseInstalledData() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return;
  const std::filesystem::path data = exe.parent_path().parent_path() / "share" / "scenecheck";
  if (!std::filesystem::is_regular_file(data / "meshes" / "catalog.yaml", ec)) return;
  ::setenv("SCENECHECK_MESHES", (data / "meshes").c_str(), /*overwrite=*/0);
  ::setenv("SCENECHECK_CAMERAS", (data / "sim" / "cameras.yaml").c_str(), 0);
}

/// One line on stderr, whatever the message holds.
int BadInput(const std::string& what) {
  std::string line = what;
  std::replace(line.begin(), line.end(), '\n', ' ');
  std::cerr << "scenecheck: " << line << '\n';
  return scenecheck::cli::kExitBadInput;
}

/// The first word that is neither an option nor an option's value, when it names no
/// subcommand (CLI11 would report only that a subcommand is required).
std::string UnknownSubcommand(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("-", 0) == 0) {
      const bool takes_value = (a == "--catalog" || a == "--cache");
      if (takes_value) ++i;
      continue;
    }
    for (const CLI::App* sub : app.get_subcommands({})) {
      if (sub->get_name() == a) return {};
    }
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    return "unknown subcommand '" + a + "' (expected one of: " + names + ")";
  }
  return {};
}

/// The first argument that reads as a number but not a finite one ("nan", "inf", "1e999"):
/// no option takes one, and range checks let NaN through. A file of that name is left
/// alone.
std::string NonFiniteNumber(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const std::string value = a.find('=') != std::string::npos && a.rfind("--", 0) == 0
                                  ? a.substr(a.find('=') + 1)
                                  : a;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    std::error_code ec;
    if (!value.empty() && *end == '\0' && !std::isfinite(v) &&
        !std::filesystem::exists(value, ec)) {
      return "'" + value + "': every number must be finite";
    }
  }
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  using namespace scenecheck::cli;
  UseInstalledData();
  scenecheck::perception::RetainFreedMemory();
  CLI::App app{"scenecheck: simulation-backed tests of robot scene interpretation"};
  app.require_subcommand(1);
  Globals globals;
  globals.catalog_path = scenecheck::sim::Catalog::DefaultPath();
  app.add_option("--catalog", globals.catalog_path, "object catalog (meshes/catalog.yaml)");
  app.add_option("--cache", globals.cache_dir,
                 "LINE-MOD template cache folder (default $SCENECHECK_CACHE, "
                 "$XDG_CACHE_HOME/scenecheck or ~/.cache/scenecheck)");
  app.add_flag("--no-recognition", globals.no_recognition,
               "run the stack with segmentation alone (no LINE-MOD + H-S)");

  std::vector<Runner> runners;
  runners.push_back(AddRunCommand(app, globals));
  runners.push_back(AddEvalCommand(app, globals));
  runners.push_back(AddInterpretCommand(app, globals));
  runners.push_back(AddGenCommand(app, globals));
  runners.push_back(AddTrainCommand(app, globals));
  runners.push_back(AddHuntCommand(app, globals));
  runners.push_back(AddParamsCommand(app, globals));
  runners.push_back(AddMergeCommand(app, globals));

  if (const std::string unknown = UnknownSubcommand(app, argc, argv); !unknown.empty()) {
    return BadInput(unknown + " (see 'scenecheck --help')");
  }
  if (const std::string bad = NonFiniteNumber(argc, argv); !bad.empty()) {
    return BadInput(bad + " (see 'scenecheck --help')");
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, as every other bad input: what was wrong, and where to look.
    return BadInput(std::string(e.what()) + " (see 'scenecheck --help')");
  }

  try {
    scenecheck::harness::RecognitionConfig recognition;
    recognition.enabled = !globals.no_recognition;
    recognition.catalog_path = globals.catalog_path;
    recognition.cache_dir = globals.cache_dir;
    scenecheck::harness::ConfigureRecognition(recognition);
    if (!globals.stack->command.empty()) {
      scenecheck::harness::ExternalStackOptions stack;
      stack.command = globals.stack->command;
      stack.timeout_s = globals.stack->timeout_s;
      scenecheck::harness::SetProcessStack(scenecheck::harness::ExternalStackFactory(stack),
                                           stack.command);
    }
    for (const Runner& run : runners) {
      const int status = run();
      if (status >= 0) return status;
    }
  } catch (const std::exception& e) {
    return BadInput(e.what());
  }
  return kExitBadInput;
}
