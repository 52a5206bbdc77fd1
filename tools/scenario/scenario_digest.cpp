// The scenario's section digests for saved states, from its resolved YAML.
#include "tools/scenario/scenario_digest.h"

#include <yaml-cpp/yaml.h>

#include "engine/state_hash.h"
#include "tools/scenario/scenario_writer.h"

namespace ftasim::scenario {

engine::ScenarioSections scenario_sections(const Scenario& scenario) {
  const YAML::Node root = YAML::Load(resolved_yaml(scenario));
  engine::ScenarioSections out;
  for (const char* name : {"module", "assembly", "initial", "payloads", "controller", "docking", "sim"}) {
    YAML::Node section = YAML::Clone(root[name]);
    // What a continuation may change: how long it runs, and its seed (random streams re-derived).
    if (std::string_view(name) == "sim" && section.IsMap()) {
      section.remove("duration_s");
      section.remove("seed");
    }
    YAML::Emitter e;
    e << section;
    engine::StateHash h;
    h.bytes(e.c_str());
    out.emplace_back(name, h.value());
  }
  return out;
}

}  // namespace ftasim::scenario
