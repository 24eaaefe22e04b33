#pragma once
// `scenecheck merge`: the --json reports of the shards of one `eval relations` or `hunt`
// (`--shard I/N`, or a Slurm job array's tasks) joined into the report of the whole run.
// For eval relations the result is byte for byte the JSON one process writes for the
// whole set; for the hunt, all but its times (elapsed_s, first_found_s).

#include <string>
#include <vector>

namespace scenecheck::harness {

struct MergeResult {
  std::string command;  ///< "eval relations" or "hunt"
  int shards = 0;
  std::string json;     ///< the merged report, as the command writes it
  std::string summary;  ///< a few lines for the terminal
};

/// Reads and joins the shard reports at `paths`. Throws std::invalid_argument "<file>:
/// <what>" when a file is not such a report, when they come from different runs
/// (command, version, stack, options), or when a shard is missing or given twice.
MergeResult MergeShardReports(const std::vector<std::string>& paths);

}  // namespace scenecheck::harness
