// `ftasim replay ...` (being written).
#include "tools/cli/commands.h"
namespace ftasim::cli {
void add_replay_commands(CLI::App&, Action&) {}
}  // namespace ftasim::cli
