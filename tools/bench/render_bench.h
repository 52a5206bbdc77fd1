// `ftasim bench render`: frames per second of the offscreen renderer on one replay, drawing only (no image output).
#pragma once

#include <CLI/CLI.hpp>

#include "tools/cli/commands.h"

namespace ftasim::bench {

void add_render_bench(CLI::App& bench, cli::Action& action);

}  // namespace ftasim::bench
