// The ftasim command verbs: each registers a CLI11 subcommand that sets the action to run.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace ftasim::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // a run that could not finish (e.g. an output could not be written)
inline constexpr int kExitBadInput = 2;  // bad flags, arguments or input files

// Set by the chosen subcommand while parsing, called after it; returns the exit code.
using Action = std::function<int()>;

void add_run_command(CLI::App& app, Action& action);
void add_analyze_commands(CLI::App& app, Action& action);
void add_replay_commands(CLI::App& app, Action& action);
void add_bench_commands(CLI::App& app, Action& action);
void add_render_command(CLI::App& app, Action& action);
void add_plan_command(CLI::App& app, Action& action);

}  // namespace ftasim::cli
