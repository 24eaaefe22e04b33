// `scenecheck params`: every parameter of the stack that `--set` and a scene's `stack:`
// section can change, with its default; and the `--set` option itself.

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "scenecheck/gen/dataset.h"
#include "scenecheck/harness/stack_params.h"

namespace scenecheck::cli {

CLI::Option* AddSeedOption(CLI::App* cmd, std::uint64_t* seed, const std::string& help) {
  // Checked as written: a conversion would wrap "-1" to 2^64 - 1.
  return cmd->add_option("--seed", *seed, help)
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            const bool digits = !text.empty() && text.size() <= 20 &&
                                text.find_first_not_of("0123456789") == std::string::npos;
            if (digits && (text.size() < 20 || text <= "18446744073709551615")) return {};
            return "a seed must be a whole number from 0 to 18446744073709551615, got '" +
                   text + "'";
          },
          "UINT64"));
}

void AddJobsOption(CLI::App* cmd, int* jobs, const std::string& help) {
  *jobs = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 64u));
  cmd->add_option("--jobs", *jobs, help + " (1-64; default: the machine's cores)")
      ->check(CLI::Range(1, 64));
}

void AddShardOption(CLI::App* cmd, ShardArgs* args, const std::string& what) {
  cmd->add_option("--shard", args->text,
                  "I/N: run only " + what + " i with i % N == I; `scenecheck merge` joins the "
                  "N shards' --json into one run's (default: the task of a Slurm job array, "
                  "else 0/1)")
      ->each([args](const std::string&) { args->given = true; });
}

void ResolveShard(const ShardArgs& args, const std::string& command, int* index, int* count) {
  gen::Shard shard = gen::ParseShard(args.text);
  if (!args.given) {
    if (const std::optional<gen::Shard> s = gen::ShardFromSlurm(std::getenv)) {
      shard = *s;
      std::cout << command << ": shard " << s->index << '/' << s->count
                << " from the Slurm job array (SLURM_ARRAY_TASK_ID)" << std::endl;
    }
  }
  *index = shard.index;
  *count = shard.count;
}

void AddStackOptions(CLI::App* cmd, const Globals& globals) {
  cmd->add_option("--stack-cmd", globals.stack->command,
                  "test this program instead of the built-in stack: it is started with "
                  "/bin/sh -c and speaks docs/stack-protocol.md over its stdin and stdout");
  cmd->add_option("--stack-timeout", globals.stack->timeout_s,
                  "seconds the program may take to answer a frame (default 10)")
      ->check(CLI::PositiveNumber);
}

void AddSetOption(CLI::App* cmd, std::vector<std::string>* settings) {
  cmd->add_option("--set", *settings,
                  "set a parameter of the stack, group.name=value (repeatable; the names and "
                  "defaults: scenecheck params)")
      ->check(CLI::Validator(
          [](std::string& assignment) -> std::string {
            harness::StackConfig check;
            try {
              harness::SetParam(&check, assignment);
            } catch (const std::invalid_argument& e) {
              return e.what();
            }
            return {};
          },
          "GROUP.NAME=VALUE"))
      ->allow_extra_args(false);
}

Runner AddParamsCommand(CLI::App& app, const Globals&) {
  auto prefix = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "params", "list the stack's parameters (for --set and a scene's stack: section)");
  cmd->add_option("prefix", *prefix,
                  "only names that start with this (seg, stacked, match, split, kb, rel)");
  return [prefix, cmd]() -> int {
    if (!cmd->parsed()) return -1;
    const harness::StackConfig defaults;
    int shown = 0;
    for (const std::string& name : harness::ParamNames()) {
      if (name.rfind(*prefix, 0) != 0) continue;
      std::cout << std::left << std::setw(40) << name << harness::ParamValue(defaults, name)
                << '\n';
      ++shown;
    }
    if (shown == 0)
      throw std::invalid_argument("params: no parameter starts with '" + *prefix + "'");
    return kExitOk;
  };
}

}  // namespace scenecheck::cli
