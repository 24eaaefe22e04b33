// `scenecheck merge FILE... --json OUT`: the shards of one eval relations or hunt joined.

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "scenecheck/harness/merge.h"
#include "scenecheck/perception/output_file.h"

namespace scenecheck::cli {

Runner AddMergeCommand(CLI::App& app, const Globals&) {
  struct Args {
    std::vector<std::string> files;
    std::string json;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "join the --json reports of the shards of one `eval relations` or `hunt` run");
  cmd->add_option("files", args->files, "the shards' --json reports, in any order")->required();
  cmd->add_option("--json", args->json, "write the whole run's report to this file")->required();
  return [args, cmd]() -> int {
    if (!cmd->parsed()) return -1;
    perception::CheckOutputFile(args->json);
    const harness::MergeResult merged = harness::MergeShardReports(args->files);
    perception::WriteOutputFile(args->json, merged.json);
    std::cout << "merge: " << merged.summary << " -> " << args->json << '\n';
    return kExitOk;
  };
}

}  // namespace scenecheck::cli
