// `ftasim bench faults`: the wall time of each step of the static fault analysis against the targets.
#pragma once

#include <CLI/CLI.hpp>

#include "tools/cli/commands.h"

namespace ftasim::bench {

void add_faults_bench(CLI::App& bench, cli::Action& action);

}  // namespace ftasim::bench
