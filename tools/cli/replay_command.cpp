// `ftasim replay info FILE`: what a replay file holds (scenario, sizes, obstacles, planned paths, member forces, frames, events, final status), as text or JSON.
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/printable_text.h"
#include "engine/replay_file.h"
#include "tools/cli/commands.h"

namespace ftasim::cli {

namespace {

using engine::printable;
using nlohmann::json;

struct InfoOptions {
  std::string path;
  bool json = false;
};

int replay_info(const InfoOptions& o) {
  std::unique_ptr<engine::ReplayReader> reader;
  try {
    reader = std::make_unique<engine::ReplayReader>(o.path);
  } catch (const engine::ReplayError& e) {
    // A bad replay is bad input: one line naming the file, exit 2 (main maps other errors to 1).
    // Escaped: the file's name may hold a newline or a terminal escape sequence.
    std::cerr << "ftasim: " << printable(e.what()) << '\n';
    return kExitBadInput;
  }
  const engine::ReplayReader& r = *reader;
  const engine::ReplayHeader& h = r.header();
  std::map<std::string, int> by_type;  // sorted, so the output does not depend on event order
  for (const auto& e : r.events()) ++by_type[e.type];
  // Every frame's member forces read once: the largest finite |force| of the whole replay.
  const std::optional<double> largest_force_N = r.largest_member_force_N();

  if (o.json) {
    json j;
    j["file"] = o.path;
    j["format_version"] = fmt::format("{}.{}", engine::kReplayVersionMajor, r.version_minor());
    j["scenario"] = h.scenario;
    j["seed"] = h.seed;
    j["level"] = h.level;
    j["modules"] = h.modules;
    j["rotors"] = h.rotors();
    j["frames"] = r.frame_count();
    j["record_rate_hz"] = h.record_rate_hz;
    j["duration_s"] = r.duration_s();
    j["scenario_duration_s"] = h.duration_s;
    j["obstacles"] = h.obstacles.size();
    j["planned_paths"] = h.planned_paths.size();
    j["member_forces"] = r.has_member_forces();
    j["member_force_max_abs_N"] = largest_force_N ? json(*largest_force_N) : json(nullptr);  // null: none, or none finite
    j["events"] = r.events().size();
    j["events_by_type"] = by_type;
    j["status"] = r.status();
    j["file_size_bytes"] = r.file_size_bytes();
    // ensure_ascii: every character past ASCII is written \uXXXX, so that neither DEL nor a C1
    // control (U+009B starts an escape sequence on some terminals), which JSON may hold raw,
    // reaches the terminal; replace: a file name that is not UTF-8 (the one string here the
    // reader has not checked) is shown with U+FFFD instead of throwing.
    std::cout << j.dump(2, ' ', true, json::error_handler_t::replace) << '\n';
    return kExitOk;
  }
  std::string events = std::to_string(r.events().size());
  if (!by_type.empty()) {
    events += " (";
    const char* sep = "";
    for (const auto& [type, n] : by_type)
      events += fmt::format("{}{} {}", std::exchange(sep, ", "), printable(type), n);
    events += ")";
  }
  // Every string from the file or the command line escaped: no terminal escape sequence from a
  // scenario's name, a status or an event type reaches the terminal.
  fmt::print("{:<14}{}\n", "replay", printable(o.path));
  fmt::print("{:<14}{}.{}\n", "format", engine::kReplayVersionMajor, r.version_minor());
  fmt::print("{:<14}{}\n{:<14}{}\n{:<14}{}\n", "scenario", printable(h.scenario), "seed", h.seed, "level", h.level);
  fmt::print("{:<14}{}\n{:<14}{}\n{:<14}{}\n", "modules", h.modules, "rotors", h.rotors(), "frames", r.frame_count());
  fmt::print("{:<14}{} Hz\n", "record rate", h.record_rate_hz);
  fmt::print("{:<14}{} s (scenario {} s)\n", "duration", r.duration_s(), h.duration_s);
  fmt::print("{:<14}{}\n{:<14}{}\n", "obstacles", h.obstacles.size(), "planned paths", h.planned_paths.size());
  fmt::print("{:<14}{}\n", "member forces",
             !r.has_member_forces() ? std::string("no")
             : largest_force_N      ? fmt::format("yes, largest |force| {:.6g} N", *largest_force_N)
                                    : std::string("yes, none finite"));
  fmt::print("{:<14}{}\n{:<14}{}\n", "events", events, "status", printable(r.status()));
  fmt::print("{:<14}{} bytes\n", "file size", r.file_size_bytes());
  return kExitOk;
}

}  // namespace

void add_replay_commands(CLI::App& app, Action& action) {
  CLI::App* replay = app.add_subcommand("replay", "inspect replay files (.ftr) written by runs");
  replay->require_subcommand(1);
  auto options = std::make_shared<InfoOptions>();
  CLI::App* info = replay->add_subcommand("info", "summary of a replay: scenario, sizes, frames, events, final status");
  info->add_option("file", options->path, "the replay file")->required();
  info->add_flag("--json", options->json, "print one JSON object instead of a table");
  info->callback([&action, options] { action = [options] { return replay_info(*options); }; });
}

}  // namespace ftasim::cli
