// The one-line message the scenario loader gives for a file's text: what the loader tests compare.
#pragma once

#include <string>

#include "tools/scenario/scenario_loader.h"

namespace ftasim::scenario::testing {

// parse_scenario's message for `text` (as file x.yaml), or "(no error)".
inline std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "x.yaml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace ftasim::scenario::testing
