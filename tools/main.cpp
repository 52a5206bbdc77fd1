// ftasim: the command line. Parses the verb and its flags, runs it, and maps errors to exit codes.
#include <iostream>

#include "engine/printable_text.h"
#include "tools/cli/commands.h"
#include "tools/cli/interrupt.h"
#include "tools/scenario/scenario_error.h"

int main(int argc, char** argv) {
  using namespace ftasim::cli;
  using ftasim::engine::printable;  // every message one line, no terminal escapes from file names or flags
  CLI::App app{"ftasim: a simulator of tetrahedral rotorcraft that assemble in flight into a fractal", "ftasim"};
  app.require_subcommand(1);
  Action action;
  add_run_command(app, action);
  add_plan_command(app, action);
  add_analyze_commands(app, action);
  add_replay_commands(app, action);
  add_bench_commands(app, action);
  add_render_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 exits with its own codes (100 and up); bad input is exit 2 throughout ftasim.
    std::cerr << "ftasim: " << printable(e.what()) << " (see 'ftasim --help')\n";
    return kExitBadInput;
  }
  try {
    return action();
  } catch (const CLI::ParseError& e) {  // a flag combination only the verb itself can check
    std::cerr << "ftasim: " << printable(e.what()) << " (see 'ftasim --help')\n";
    return kExitBadInput;
  } catch (const Interrupted& e) {  // SIGINT, SIGTERM or SIGHUP: stopped cleanly at a check point
    std::cerr << "ftasim: " << e.what() << '\n';
    return e.exit_code();
  } catch (const ftasim::scenario::ScenarioError& e) {
    std::cerr << printable(e.what()) << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ftasim: error: " << printable(e.what()) << '\n';
    return kExitFailure;
  }
}
