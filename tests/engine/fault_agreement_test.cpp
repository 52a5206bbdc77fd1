// Flight agrees with the static fault analysis (issue 12): sets the hover LP keeps feasible with over a quarter of the healthy control margin keep hovering after detection; the smallest fatal set does not.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "assembly/allocation.h"
#include "assembly/assembly_mass.h"
#include "assembly/control_margin.h"
#include "assembly/fatal_failures.h"
#include "assembly/gravity.h"
#include "assembly/hover_feasibility.h"
#include "assembly/rotor_set.h"
#include "engine/simulation.h"

namespace ftasim::engine {
namespace {

// The bounds for "keeps hovering".
constexpr double kMaxTilt_deg = 30.0;
constexpr double kMaxAltitudeError_m = 0.5;
constexpr double kMaxYawRate_deg_s = 90.0;
// The documented threshold (docs/faults.md, "Flight agrees with the analysis"): flight must keep
// hover for a set the LP finds feasible with a control margin above this fraction of the healthy
// assembly's. The issue allows at most a quarter; a quarter is taken, the least conservative.
constexpr double kMarginFraction = 0.25;

constexpr double kHoverHeight_m = 3.0;
// The fault strikes after a second of hover (the flight starts at the hover speeds: no error
// before the fault) and is detected in the same step (`immediate`). The window is all of the 5 s
// from that step on: the failed rotors' spin-down (30 ms motor lag) and the controller's
// recovery are what a user sees, so no transient is left out.
constexpr double kFaultAt_s = 1.0;
constexpr double kWindow_s = 5.0;

// Distinct sets drawn per size: more at min_fatal - 1, the size closest to the analysis's edge,
// where at least kMinFlownAtEdge must pass the filter (so it cannot silently empty the test).
constexpr int kDrawsAtEdge = 40;
constexpr int kMinFlownAtEdge = 10;
constexpr int kDrawsPerSize = 20;
// Sets of min_fatal failures and more that must pass the filter too: the analysis keeps some of
// those feasible (docs/faults.md's random sets), and flight must agree on them as well.
constexpr int kMinFlownBeyondEdge = 10;
constexpr std::uint64_t kSeed = 12;  // issue 12

// A whole level-`level` assembly hovering in place, collapsed (one rigid body), for the window.
scenario::Scenario hovering(int level) {
  scenario::Scenario s;
  s.assembly.level = level;
  s.assembly.representation = scenario::Representation::Collapsed;
  scenario::InitialBody b;
  b.level = level;
  b.position_m = {0.0, 0.0, kHoverHeight_m};
  s.initial = {b};
  s.sim.duration_s = kFaultAt_s + kWindow_s;
  return s;
}

// The static analysis as `ftasim analyze hover` makes it (tools/cli/analyze_command.cpp): the
// scenario's module with no lower speed bound (PHYSICS.md section 1b), its assembly_mass and
// assembly_rotors, the frame-loss thrust bounds (no identical-rotor flag).
struct Analysis {
  assembly::AssemblyMass mass;
  std::vector<assembly::Rotor> rotors;
  assembly::HoverProblem problem;
  double healthy_margin = 0;
};

Analysis analysis_of(const scenario::Scenario& s) {
  assembly::ModuleSpec module = s.module;
  module.rotor.speed_min_rad_s = 0.0;
  Analysis a;
  a.mass = assembly::assembly_mass(module, s.assembly.level);
  a.rotors = assembly::assembly_rotors(module, s.assembly.level);
  a.problem = assembly::hover_problem(a.rotors, a.mass.total.com_m, module.rotor, a.mass.total.mass_kg * assembly::kGravity_m_s2);
  a.healthy_margin = assembly::control_margin(a.problem, {});
  return a;
}

// The worst of the window: crash or lost control end the run (status), the rest is measured.
struct HoverRecord {
  RunStatus status = RunStatus::Ok;
  double max_tilt_deg = 0, max_altitude_error_m = 0, max_yaw_rate_deg_s = 0;
  double max_horizontal_error_m = 0;  // printed, not bounded: the issue bounds the altitude only
  bool kept() const {
    return status == RunStatus::Ok && max_tilt_deg < kMaxTilt_deg && max_altitude_error_m < kMaxAltitudeError_m &&
           max_yaw_rate_deg_s < kMaxYawRate_deg_s;
  }
};

std::string describe(const HoverRecord& r) {
  char line[160];
  std::snprintf(line, sizeof line, "%s, tilt %.2f deg, altitude error %.3f m, yaw rate %.1f deg/s, horizontal %.3f m",
                std::string(status_name(r.status)).c_str(), r.max_tilt_deg, r.max_altitude_error_m, r.max_yaw_rate_deg_s,
                r.max_horizontal_error_m);
  return line;
}

std::string describe(const std::vector<int>& failed, const HoverRecord& r) {
  std::string rotors;
  for (const int j : failed) {
    if (!rotors.empty()) rotors += ',';
    rotors += std::to_string(j);
  }
  return "failed {" + rotors + "}: " + describe(r);
}

HoverRecord fly_with_failed(const scenario::Scenario& hover, const std::vector<int>& failed) {
  scenario::Scenario s = hover;
  scenario::FaultSpec f;
  f.t_s = kFaultAt_s;
  f.rotors = failed;
  f.detection = scenario::FaultDetection::Immediate;
  s.faults = {f};
  Simulation sim(s);
  HoverRecord r;
  while (!sim.finished()) {
    sim.step();
    // The step that starts at the fault's time is the first one struck; it ends dt later.
    if (sim.time_s() <= kFaultAt_s + 1e-9 || sim.status() != RunStatus::Ok) continue;
    const BodyState x = sim.body_state(0);
    const Eigen::Vector3d p = sim.body_position_W(0);
    r.max_tilt_deg = std::max(r.max_tilt_deg, tilt_deg(x.q_WB));
    r.max_altitude_error_m = std::max(r.max_altitude_error_m, std::abs(p.z() - kHoverHeight_m));
    r.max_yaw_rate_deg_s = std::max(r.max_yaw_rate_deg_s, std::abs(x.omega_W.z()) * 180.0 / M_PI);
    r.max_horizontal_error_m = std::max(r.max_horizontal_error_m, std::hypot(p.x(), p.y()));
  }
  r.status = sim.status();
  return r;
}

// `size` distinct rotors of `rotors`, ascending: a partial Fisher-Yates shuffle. The generator's
// output is reduced modulo the range (a bias below 2^-57 at 64 rotors) rather than through
// std::uniform_int_distribution, whose algorithm each standard library chooses: the same sets
// on every platform.
std::vector<int> draw_set(std::mt19937_64& rng, int rotors, int size) {
  std::vector<int> ids(static_cast<std::size_t>(rotors));
  for (int i = 0; i < rotors; ++i) ids[static_cast<std::size_t>(i)] = i;
  for (int i = 0; i < size; ++i) {
    const auto pick = static_cast<std::size_t>(i) + static_cast<std::size_t>(rng() % static_cast<std::uint64_t>(rotors - i));
    std::swap(ids[static_cast<std::size_t>(i)], ids[pick]);
  }
  std::vector<int> set(ids.begin(), ids.begin() + size);
  std::sort(set.begin(), set.end());
  return set;
}

// Up to `count` distinct sets of `size` (fewer where fewer exist: 16 of one rotor at level 1).
std::vector<std::vector<int>> distinct_sets(std::mt19937_64& rng, int rotors, int size, int count) {
  std::set<std::vector<int>> sets;
  for (int tries = 0; static_cast<int>(sets.size()) < count && tries < 50 * count; ++tries) sets.insert(draw_set(rng, rotors, size));
  return {sets.begin(), sets.end()};
}

// The sizes flown: min_fatal - 1 and min_fatal, and a sweep from 1 to below 2 min_fatal in
// quarters of min_fatal, where random sets still often keep the margin (docs/faults.md's table).
std::vector<int> sizes_to_fly(int min_fatal) {
  std::set<int> sizes = {min_fatal - 1, min_fatal};
  const int step = (min_fatal + 3) / 4;
  for (int k = 1; k < 2 * min_fatal; k += step) sizes.insert(k);
  sizes.erase(0);
  return {sizes.begin(), sizes.end()};
}

void expect_sets_above_the_threshold_keep_hover(int level) {
  const scenario::Scenario hover = hovering(level);
  const Analysis a = analysis_of(hover);
  const int rotors = static_cast<int>(a.problem.rotor_count());
  const int min_fatal = assembly::min_fatal_failures(a.problem).upper_bound;
  ASSERT_GT(min_fatal, 1);
  const double threshold = kMarginFraction * a.healthy_margin;
  std::printf("level %d: %d rotors, healthy margin %.4f, threshold %.4f, min_fatal %d\n", level, rotors, a.healthy_margin,
              threshold, min_fatal);
  std::mt19937_64 rng(kSeed);
  int flown_beyond_edge = 0;
  for (const int size : sizes_to_fly(min_fatal)) {
    const int draws = size == min_fatal - 1 ? kDrawsAtEdge : kDrawsPerSize;
    const std::vector<std::vector<int>> sets = distinct_sets(rng, rotors, size, draws);
    int flown = 0;
    HoverRecord worst;
    for (const std::vector<int>& failed : sets) {
      if (!assembly::hover_feasibility(a.problem, failed).feasible) continue;
      if (assembly::control_margin(a.problem, failed) <= threshold) continue;
      ++flown;
      const HoverRecord r = fly_with_failed(hover, failed);
      EXPECT_TRUE(r.kept()) << "level " << level << ", " << describe(failed, r);
      if (r.status != RunStatus::Ok) worst.status = r.status;
      worst.max_tilt_deg = std::max(worst.max_tilt_deg, r.max_tilt_deg);
      worst.max_altitude_error_m = std::max(worst.max_altitude_error_m, r.max_altitude_error_m);
      worst.max_yaw_rate_deg_s = std::max(worst.max_yaw_rate_deg_s, r.max_yaw_rate_deg_s);
      worst.max_horizontal_error_m = std::max(worst.max_horizontal_error_m, r.max_horizontal_error_m);
    }
    std::printf("  %2d failed: %2zu drawn, %2d flown, worst %s\n", size, sets.size(), flown,
                flown ? describe(worst).c_str() : "-");
    if (size == min_fatal - 1) {
      EXPECT_GE(flown, kMinFlownAtEdge) << "level " << level << ": too few sets of min_fatal - 1 passed the filter";
    }
    if (size >= min_fatal) flown_beyond_edge += flown;
  }
  EXPECT_GE(flown_beyond_edge, kMinFlownBeyondEdge) << "level " << level << ": too few sets of min_fatal or more passed the filter";
}

// Only the analysis's example set, not every infeasible one: a set short of yaw torque by a
// little keeps level and altitude and spins up slowly, which 5 s of the bounds may not catch
// (docs/faults.md, "Beyond the test").
void expect_the_smallest_fatal_set_loses_hover(int level) {
  const scenario::Scenario hover = hovering(level);
  const Analysis a = analysis_of(hover);
  const assembly::FatalSearch fatal = assembly::min_fatal_failures(a.problem);
  ASSERT_TRUE(fatal.proven) << "level " << level << ": the minimum is only bounded, " << fatal.lower_bound << " to "
                            << fatal.upper_bound;
  ASSERT_FALSE(fatal.example_fatal_set.empty());
  ASSERT_FALSE(assembly::hover_feasibility(a.problem, fatal.example_fatal_set).feasible);
  const HoverRecord r = fly_with_failed(hover, fatal.example_fatal_set);
  std::printf("level %d, the smallest fatal set (%d rotors, margin %.4f): %s\n", level, fatal.upper_bound,
              assembly::control_margin(a.problem, fatal.example_fatal_set), describe(fatal.example_fatal_set, r).c_str());
  EXPECT_FALSE(r.kept()) << "level " << level << ", " << describe(fatal.example_fatal_set, r);
}

// The analysis builds its own assembly from the module spec; flight agrees with it only if the
// engine flies that same one (the weight the LP holds up is assembly_mass's).
TEST(FaultAgreement, TheEngineFliesTheMassAndRotorsTheAnalysisHoldsUp) {
  for (const int level : {1, 2}) {
    const scenario::Scenario hover = hovering(level);
    const Analysis a = analysis_of(hover);
    const Simulation sim(hover);
    const BodyModel& body = sim.body(0).model;
    EXPECT_NEAR(body.mass_kg(), a.mass.total.mass_kg, 1e-12 * a.mass.total.mass_kg) << level;
    EXPECT_LT((body.mass_G.com_m - a.mass.total.com_m).norm(), 1e-12) << level;
    // The allocator's effectiveness, column by flat rotor id, is the analysis's rotors'.
    const assembly::Effectiveness& flown = sim.body(0).allocator->effectiveness();
    const assembly::Effectiveness analysed = assembly::effectiveness_matrix(
        a.rotors, a.mass.total.com_m, hover.module.rotor.k_thrust_N_per_rad2s2, hover.module.rotor.k_drag_Nm_per_rad2s2);
    ASSERT_EQ(flown.cols(), analysed.cols()) << level;
    for (Eigen::Index j = 0; j < flown.cols(); ++j) {
      const int id = body.rotors[static_cast<std::size_t>(j)].id.value;
      EXPECT_LT((flown.col(j) - analysed.col(id)).norm(), 1e-12 * analysed.col(id).norm()) << level << " rotor " << id;
    }
  }
}

TEST(FaultAgreement, Level1SetsFeasibleWithAQuarterOfTheHealthyMarginKeepHoverAfterDetection) {
  expect_sets_above_the_threshold_keep_hover(1);
}

TEST(FaultAgreement, Level2SetsFeasibleWithAQuarterOfTheHealthyMarginKeepHoverAfterDetection) {
  expect_sets_above_the_threshold_keep_hover(2);
}

TEST(FaultAgreement, Level1SmallestFatalSetLosesHover) { expect_the_smallest_fatal_set_loses_hover(1); }

TEST(FaultAgreement, Level2SmallestFatalSetLosesHover) { expect_the_smallest_fatal_set_loses_hover(2); }

}  // namespace
}  // namespace ftasim::engine
