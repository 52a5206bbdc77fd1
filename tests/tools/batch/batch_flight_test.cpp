// Tests of tools/batch/batch_flight: a run's row is the same whenever it is flown, its metrics are the flight's summary keys with the criteria on them, and a run whose values do not fit is recorded as failed with the reason.
#include "tools/batch/batch_flight.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "engine/simulation.h"
#include "tests/scratch_folder.h"
#include "tools/batch/batch_run.h"

namespace ftasim::batch {
namespace {

namespace fs = std::filesystem;

BatchFile batch(const fs::path& d, const std::string& vary) {
  std::ofstream(d / "hover.yaml") << "format: ftasim/1\ninitial: [{position_m: [0, 0, 2]}]\nsim: {duration_s: 1}\n";
  return parse_batch_file("format: ftasim-batch/1\nscenario: hover.yaml\nseed: 3\nvary:\n" + vary +
                              "metrics: [status, max_tilt_deg, final_position_error_m, no_such_key]\n"
                              "success:\n  steady: \"status == 'ok' and max_tilt_deg < 5\"\n  missing: no_such_key == null\n",
                          (d / "b.yaml").string());
}

TEST(BatchFlight, ARowIsTheFlightsAndTheSameWheneverItIsFlown) {
  const fs::path d = testing::scratch_folder("batch", "flight");
  const BatchFile b = batch(d, "  - {key: \"wind.velocity_m_s[0]\", uniform: [0, 2]}\n");
  const RunRow row = fly_run(b, 2), again = fly_run(b, 2), other = fly_run(b, 3);
  EXPECT_EQ(row_json(row).dump(), row_json(again).dump());
  EXPECT_NE(row.state_hash, other.state_hash);
  ASSERT_EQ(row.status, "ok") << row.reason;
  EXPECT_TRUE(row.success["steady"].get<bool>());
  EXPECT_TRUE(row.success["missing"].get<bool>());
  EXPECT_TRUE(row.metrics["no_such_key"].is_null());
  // The same as flying the run's scenario directly.
  engine::Simulation sim(run_inputs(b, 2).scenario, 1);
  while (!sim.finished()) sim.step();
  EXPECT_EQ(sim.state_hash(), row.state_hash);
  EXPECT_EQ(row.values["wind.velocity_m_s[0]"].get<double>(), run_inputs(b, 2).scenario.wind.velocity_m_s[0]);
  const nlohmann::json j = row_json(row);
  EXPECT_EQ(j["state_hash"].get<std::string>().size(), 16u);
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), run_seed(3, 2));
  fs::remove_all(d);
}

TEST(BatchFlight, ARunWhoseValuesDoNotFitIsRecordedAsFailed) {
  const fs::path d = testing::scratch_folder("batch", "flight_bad");
  const BatchFile b = batch(d, "  - {key: sim.landing_speed_m_s, uniform: [-2, -1]}\n");
  const RunRow row = fly_run(b, 0);
  EXPECT_EQ(row.status, "failed");
  EXPECT_NE(row.reason.find("sim.landing_speed_m_s"), std::string::npos) << row.reason;
  const nlohmann::json j = row_json(row);
  EXPECT_FALSE(j.contains("state_hash"));
  EXPECT_TRUE(j["metrics"].empty());
  fs::remove_all(d);
}

}  // namespace
}  // namespace ftasim::batch
