// Loading a scenario file (format ftasim/1) strictly into a Scenario with every default filled in.
#pragma once

#include <string>

#include "engine/scenario.h"
#include "tools/scenario/scenario_error.h"

namespace ftasim::scenario {

// Reads and checks the file at `path`. Any problem, an unreadable file included, is a
// ScenarioError naming the file as given (and the line, column and key where it can).
// `source` is `path` as given; `name` defaults to the file's stem.
Scenario load_scenario(const std::string& path);

// The same from text; `source_name` stands for the file in messages and in `source`.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name);

}  // namespace ftasim::scenario
