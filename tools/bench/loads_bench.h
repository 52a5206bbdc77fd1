// `ftasim bench loads`: the latch-load solve of a hovering n-assembly per record step, and its one-off set-up, against the 20 ms.
#pragma once

#include <CLI/CLI.hpp>

#include "tools/cli/commands.h"

namespace ftasim::bench {

void add_loads_bench(CLI::App& bench, cli::Action& action);

}  // namespace ftasim::bench
