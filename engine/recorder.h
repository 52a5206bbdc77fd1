// RunRecorder: a run's outputs (timeseries.csv, events.jsonl, replay.ftr, summary.json, ...), committed together at the end.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/latch_loads.h"
#include "engine/replay_file.h"
#include "engine/simulation.h"
#include "engine/staged_file.h"

namespace ftasim::engine {

// Column names of timeseries.csv, one row per body per record time (docs/outputs.md).
const std::vector<std::string>& timeseries_columns();

// Every name a run writes in its output folder, summary.json last. A completed run replaces all of
// them together and removes those it did not write this time, so that a folder never holds files
// of two runs; a later version that adds an output adds its name here.
const std::vector<std::string>& run_output_names();
// The one of them written only on request (`ftasim run --profile`): the run's wall times, kept out
// of the other outputs so that those are the same on every machine.
inline constexpr std::string_view kProfileOutputName = "profile.json";

class RunRecorder {
 public:
  // Creates `dir` (and any missing parents), removes the stale temporaries a killed run left
  // there, and starts the files as owned temporaries.
  RunRecorder(const std::string& dir, const Simulation& sim);
  // Destroyed before finish() (an interrupt, an error): every temporary is removed and the
  // folders it created are removed again when empty, so the folder is left as it was.
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  // A whole output known up front (`name` one of run_output_names()), staged now and committed
  // with the rest.
  void add_file(const std::string& name, const std::string& contents);
  // One record: a timeseries row per body and a replay frame. Call when sim.record_due().
  void record(const Simulation& sim);
  // Drains the simulation's events into events.jsonl and the replay.
  void events(Simulation& sim);
  // The summary; everything renamed into place: the folder's old summary.json is removed first
  // and the new one renamed last, so a summary.json always belongs to the files beside it; old
  // outputs of names this run did not write are removed. Returns the summary.
  // `more`: keys the caller adds to summary.json (a self-assembly's plan: tools/cli/run_command.cpp).
  nlohmann::json finish(Simulation& sim, const nlohmann::json& more = nlohmann::json::object());
  // The latch loads' totals so far (zeros without outputs.latch_loads): what a saved state carries.
  LatchLoadTotals latch_totals() const { return latch_ ? latch_->totals() : LatchLoadTotals{}; }

 private:
  std::string dir_;
  std::vector<std::string> created_folders_;  // made by this run, deepest last
  bool finished_ = false;
  std::unique_ptr<StagedFile> timeseries_, events_;
  std::unique_ptr<LatchLoads> latch_;        // outputs.latch_loads
  std::unique_ptr<StagedFile> latch_file_;   // latch_loads.csv
  std::vector<std::unique_ptr<StagedFile>> whole_files_;  // added by add_file
  std::unique_ptr<ReplayWriter> replay_;
  std::vector<double> pose7_, speeds_;
  std::vector<std::uint16_t> body_of_module_;
  std::vector<std::uint8_t> flags_;
  std::string row_;  // reused buffer
};

// The summary of a finished (or stopped) run: what summary.json holds.
nlohmann::json run_summary(const Simulation& sim);

}  // namespace ftasim::engine
