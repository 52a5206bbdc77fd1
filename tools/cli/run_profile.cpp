// profile.json of `ftasim run --profile`: built from the stage timers, then printed from its own numbers.
#include "tools/cli/run_profile.h"

#include <algorithm>
#include <numeric>
#include <thread>

#include <fmt/core.h>

// Set by tools/CMakeLists.txt for this file only (a version bump recompiles one file).
#ifndef FTASIM_VERSION
#define FTASIM_VERSION "unknown"
#endif
#ifndef FTASIM_BUILD_TYPE
#define FTASIM_BUILD_TYPE "unknown"
#endif

namespace ftasim::cli {

nlohmann::json run_profile(const engine::Simulation& sim, const engine::StageProfile& stages, double wall_s) {
  nlohmann::json j;
  j["ftasim_version"] = FTASIM_VERSION;
  j["build_type"] = FTASIM_BUILD_TYPE;
  j["scenario"] = sim.scenario().name;
  j["seed"] = sim.scenario().sim.seed;
  j["wall_s"] = wall_s;
  j["simulated_s"] = sim.time_s();
  j["steps"] = sim.steps();
  j["real_time_factor"] = wall_s > 0 ? sim.time_s() / wall_s : 0.0;
  j["threads"] = sim.threads();
  j["hardware_concurrency"] = std::thread::hardware_concurrency();  // 0 where the system does not say
  std::int64_t total_ns = 0;
  for (std::size_t i = 0; i < engine::kStageNames.size(); ++i) total_ns += stages.total_ns(static_cast<engine::Stage>(i));
  j["stages_total_s"] = static_cast<double>(total_ns) * 1e-9;
  // Every stage, in a fixed order, ran or not: a reader finds the same keys in every file.
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < engine::kStageNames.size(); ++i) {
    const auto s = static_cast<engine::Stage>(i);
    const std::int64_t calls = stages.calls(s), ns = stages.total_ns(s);
    list.push_back({{"name", engine::kStageNames[i]},
                    {"calls", calls},
                    {"total_s", static_cast<double>(ns) * 1e-9},
                    {"mean_us", calls > 0 ? static_cast<double>(ns) * 1e-3 / static_cast<double>(calls) : 0.0},
                    {"share", total_ns > 0 ? static_cast<double>(ns) / static_cast<double>(total_ns) : 0.0},
                    {"threads", stages.threads(s)}});
  }
  j["stages"] = list;
  const std::vector<double>& merges = sim.merge_wall_s();
  j["merges"] = {{"count", merges.size()},
                 {"wall_s", merges},
                 {"total_s", std::accumulate(merges.begin(), merges.end(), 0.0)},
                 {"max_s", merges.empty() ? 0.0 : *std::max_element(merges.begin(), merges.end())}};
  return j;
}

std::string profile_table(const nlohmann::json& p) {
  std::string out = fmt::format("\nstage profile ({} steps, {:.3f} s wall, {:.1f} x real time, {} thread{}):\n",
                                p["steps"].get<std::int64_t>(), p["wall_s"].get<double>(),
                                p["real_time_factor"].get<double>(), p["threads"].get<int>(),
                                p["threads"].get<int>() == 1 ? "" : "s");
  for (const nlohmann::json& s : p["stages"]) {
    if (s["calls"].get<std::int64_t>() == 0) continue;
    out += fmt::format("  {:<10} {:>10} calls {:>12.3f} ms {:>9.2f} us/call {:>6.1f} %  {} thread{}\n",
                       s["name"].get<std::string>(), s["calls"].get<std::int64_t>(), 1e3 * s["total_s"].get<double>(),
                       s["mean_us"].get<double>(), 100.0 * s["share"].get<double>(), s["threads"].get<int>(),
                       s["threads"].get<int>() == 1 ? "" : "s");
  }
  const nlohmann::json& m = p["merges"];
  if (m["count"].get<std::size_t>() > 0)
    out += fmt::format("  merges: {}, the largest {:.3f} ms (inside dock)\n", m["count"].get<std::size_t>(),
                       1e3 * m["max_s"].get<double>());
  return out;
}

}  // namespace ftasim::cli
