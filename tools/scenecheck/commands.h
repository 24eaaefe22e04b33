#pragma once
// Subcommands of the scenecheck command line. Each one lives in its own cmd_*.cpp:
// Add*Command registers its options on the app and returns a runner that is called
// when that subcommand was parsed. A runner returns the exit status (0 ok, 1 a check
// failed, 2 bad input) and may throw std::exception for bad input.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace scenecheck::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitCheckFailed = 1;
inline constexpr int kExitBadInput = 2;

/// `--stack-cmd CMD` and `--stack-timeout S`: the stack under test is a program.
struct StackArgs {
  std::string command;  ///< empty: the paper's stack
  double timeout_s = 10.0;
};

/// Options every subcommand shares.
struct Globals {
  std::string catalog_path;  ///< meshes/catalog.yaml
  std::string cache_dir;     ///< template cache; empty: harness::DefaultCacheDir()
  bool no_recognition = false;  ///< the stack runs segmentation alone
  /// Set by the subcommands that run a stack (AddStackOptions); main applies it.
  std::shared_ptr<StackArgs> stack = std::make_shared<StackArgs>();
};

using Runner = std::function<int()>;

Runner AddRunCommand(CLI::App& app, const Globals& globals);
Runner AddEvalCommand(CLI::App& app, const Globals& globals);
Runner AddInterpretCommand(CLI::App& app, const Globals& globals);
Runner AddGenCommand(CLI::App& app, const Globals& globals);
Runner AddTrainCommand(CLI::App& app, const Globals& globals);
Runner AddHuntCommand(CLI::App& app, const Globals& globals);
Runner AddParamsCommand(CLI::App& app, const Globals& globals);
Runner AddMergeCommand(CLI::App& app, const Globals& globals);
/// `eval realism` (cmd_realism.cpp), registered by AddEvalCommand; the runner returns
/// -1 when it was not the subcommand parsed.
Runner AddRealismOptions(CLI::App* eval);

/// `--range MIN MAX` and `--sensor NAME` of a subcommand that reads recordings.
struct RangeArgs {
  std::vector<double> range_m;  ///< empty: the sensor preset's, or the caller's default
  std::string sensor;
};
void AddRangeOptions(CLI::App* cmd, RangeArgs* args);
/// The range the options give: the preset's, then --range over it; *min_m and *max_m
/// keep their values when neither is given. Throws std::invalid_argument for an unknown
/// preset or a range that is not 0 < MIN < MAX.
void ResolveRange(const RangeArgs& args, double* min_m, double* max_m);

/// Adds `--seed N`, N a whole number from 0 to 2^64 - 1 as written (no sign, no wrap).
CLI::Option* AddSeedOption(CLI::App* cmd, std::uint64_t* seed, const std::string& help);

/// Adds `--set group.name=value` (repeatable) to a subcommand that runs the stack; each
/// assignment is checked while parsing (harness::SetParam), so a bad one is a parse error.
void AddSetOption(CLI::App* cmd, std::vector<std::string>* settings);

/// Adds `--stack-cmd CMD` and `--stack-timeout S` to a subcommand that runs a stack.
void AddStackOptions(CLI::App* cmd, const Globals& globals);

/// `--shard I/N` of eval relations and hunt (gen has its own).
struct ShardArgs {
  std::string text = "0/1";
  bool given = false;
};
void AddShardOption(CLI::App* cmd, ShardArgs* args, const std::string& what);
/// The shard: --shard when given, else a Slurm job array's task (said on stdout, as
/// "<command>: shard I/N from the Slurm job array"), else 0/1. Throws
/// std::invalid_argument for a malformed --shard or a task outside its array.
void ResolveShard(const ShardArgs& args, const std::string& command, int* index, int* count);

/// Adds `--jobs N`, N in [1, 64], and sets *jobs to its default: the machine's cores.
void AddJobsOption(CLI::App* cmd, int* jobs, const std::string& help);

}  // namespace scenecheck::cli
