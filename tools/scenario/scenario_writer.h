// Writing a Scenario back as a complete ftasim/1 file, every default filled in (the resolved scenario).
#pragma once

#include <string>

#include "engine/scenario.h"

namespace ftasim::scenario {

// The whole scenario in the schema the loader reads, every key written, numbers in their
// shortest exact form: parse_scenario(resolved_yaml(s), s.source) == s for any loaded s.
// The first line is a comment naming the source file.
std::string resolved_yaml(const Scenario& scenario);

}  // namespace ftasim::scenario
