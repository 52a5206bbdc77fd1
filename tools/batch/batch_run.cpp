// A batch run's inputs: the resolved base as YAML, the seed and every drawn value set at its key, read back through the scenario loader.
#include "tools/batch/batch_run.h"

#include <algorithm>

#include <fmt/core.h>
#include <yaml-cpp/yaml.h>

#include "assembly/ids.h"

#include "tools/scenario/scenario_loader.h"
#include "tools/scenario/scenario_writer.h"

namespace ftasim::batch {

RunInputs run_inputs(const BatchFile& batch, std::int64_t index) {
  RunInputs r;
  r.index = index;
  r.seed = run_seed(batch.seed, static_cast<std::uint64_t>(index));
  scenario::Scenario base = batch.base;
  // Every module's uncertainty entry written out when a key names one, so that [*] and [N] meet
  // a whole list of nominal entries.
  const bool names_uncertainty = std::any_of(batch.vary.begin(), batch.vary.end(), [](const Varied& v) {
    return v.key.size() >= 2 && v.key[0].key == "uncertainty" && v.key[1].key == "modules";
  });
  if (names_uncertainty) {
    int spares = 0;
    if (!base.assembly.goal)
      for (const scenario::InitialBody& b : base.initial)
        spares += b.first_module >= static_cast<int>(assembly::modules_in_level(base.assembly.level)) ? 1 : 0;
    base.uncertainty.modules.resize(static_cast<std::size_t>(assembly::modules_in_level(base.assembly.level) + spares));
  }
  base.sim.seed = r.seed;
  YAML::Node root = YAML::Load(scenario::resolved_yaml(base));
  // The resolved file leaves out a calm `wind`: written out when a key names it.
  const bool names_wind = std::any_of(batch.vary.begin(), batch.vary.end(), [](const Varied& v) { return v.key[0].key == "wind"; });
  if (names_wind && !root["wind"]) root["wind"]["velocity_m_s"] = YAML::Load("[0, 0, 0]");
  engine::RandomStream stream(r.seed, engine::RandomPurpose::BatchSample);
  for (const Varied& v : batch.vary) {
    std::vector<KeyPath> paths;
    try {
      paths = expand(root, v.key);
    } catch (const KeyPathError& e) {
      throw scenario::ScenarioError(batch.source, 0, 0, "vary", e.what());
    }
    for (const KeyPath& p : paths) {
      const Sample x = draw(v.distribution, stream);
      set_scalar(root, p, sample_text(x));
      r.values.emplace_back(key_path_text(p), x);
    }
  }
  YAML::Emitter out;
  out << root;
  // Named so that an error says whose values it is about (its line is of the generated file; its
  // key is what matters).
  r.scenario = scenario::parse_scenario(out.c_str(), fmt::format("{} with run {}'s values", batch.base.source, index));
  r.scenario.source = batch.base.source;
  r.scenario.name = batch.base.name;
  return r;
}

}  // namespace ftasim::batch
