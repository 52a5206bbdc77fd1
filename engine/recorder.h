// RunRecorder: a run's outputs (timeseries.csv, events.jsonl, replay.ftr, summary.json), committed together at the end.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/replay_file.h"
#include "engine/simulation.h"
#include "engine/staged_file.h"

namespace ftasim::engine {

// Column names of timeseries.csv, one row per body per record time (docs/outputs.md).
const std::vector<std::string>& timeseries_columns();

class RunRecorder {
 public:
  // Creates `dir` and starts the files as temporaries there.
  RunRecorder(const std::string& dir, const Simulation& sim);
  // One record: a timeseries row per body and a replay frame. Call when sim.record_due().
  void record(const Simulation& sim);
  // Drains the simulation's events into events.jsonl and the replay.
  void events(Simulation& sim);
  // The summary; everything renamed into place. Returns the summary.
  nlohmann::json finish(Simulation& sim);

 private:
  std::string dir_;
  std::unique_ptr<StagedFile> timeseries_, events_;
  std::unique_ptr<ReplayWriter> replay_;
  std::vector<double> pose7_, speeds_;
  std::vector<std::uint16_t> body_of_module_;
  std::vector<std::uint8_t> flags_;
  std::string row_;  // reused buffer
};

// The summary of a finished (or stopped) run: what summary.json holds.
nlohmann::json run_summary(const Simulation& sim);

}  // namespace ftasim::engine
