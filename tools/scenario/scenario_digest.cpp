// The scenario's section digests for saved states, from its resolved YAML.
#include "tools/scenario/scenario_digest.h"

#include <yaml-cpp/yaml.h>

#include "engine/state_hash.h"
#include "tools/scenario/scenario_writer.h"

namespace ftasim::scenario {

engine::ScenarioSections scenario_sections(const Scenario& scenario) {
  const YAML::Node root = YAML::Load(resolved_yaml(scenario));
  engine::ScenarioSections out;
  const YAML::Node& sections = root;
  for (const char* name : {"module", "assembly", "initial", "obstacles", "payloads", "uncertainty", "wind", "controller", "docking", "sim"}) {
    // A field without obstacles has no such section: a null one, the same for every such field.
    YAML::Node section = sections[name] ? YAML::Clone(sections[name]) : YAML::Node(YAML::NodeType::Null);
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
