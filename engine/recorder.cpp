// RunRecorder: streaming the run's outputs to temporaries and committing them together.
#include "engine/recorder.h"
#include "assembly/gravity.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <fmt/core.h>

#include "assembly/module_geometry.h"
#include "engine/body_runtime.h"
#include "engine/event_json.h"
#include "engine/temporary_file.h"

namespace ftasim::engine {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kGravity = assembly::kGravity_m_s2;

// Z-Y-X Euler angles (roll, pitch, yaw) of world-from-body R, degrees.
Eigen::Vector3d rpy_deg(const Eigen::Matrix3d& R) {
  const double pitch = -std::asin(std::clamp(R(2, 0), -1.0, 1.0));
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))) * kRadToDeg;
}

// Planned paths are sampled this often, and at most this many intervals each (a longer path is
// sampled more coarsely): the header stays small and the polyline smooth to the eye at any speed
// the planner flies.
constexpr double kPathSamples_per_s = 10.0;
constexpr int kPathIntervalsMax = 10000;
// Path points are stored to the micrometre: the replay is for drawing (its frames are float32),
// and the shorter numbers keep the header of a 64-module plan (15 600 samples) near half a megabyte.
double to_micrometre(double x_m) { return std::round(x_m * 1e6) / 1e6 + 0.0; }  // + 0.0: never -0.0

ReplayObstacle replay_obstacle(const scenario::Obstacle& o) {
  ReplayObstacle r;
  r.shape = o.shape == scenario::ObstacleShape::Box ? ReplayObstacleShape::Box : ReplayObstacleShape::Cylinder;
  r.centre_m = o.centre_m;
  if (r.shape == ReplayObstacleShape::Box) {
    r.size_m = o.size_m;
    r.yaw_deg = o.yaw_deg;
  } else {
    r.radius_m = o.radius_m;
    r.height_m = o.height_m;
  }
  return r;
}

// The reference path of an initial body flying `path: spline` (the planner's transfers), from
// t = 0 to its last waypoint, which is sampled exactly.
ReplayPlannedPath planned_path(int body, const scenario::InitialBody& init) {
  const assembly::FlightSpline spline = flight_spline_of(init);
  const double end_s = init.waypoints.back().t_s;
  const int intervals = static_cast<int>(std::min<double>(std::ceil(end_s * kPathSamples_per_s - 1e-9), kPathIntervalsMax));
  ReplayPlannedPath p;
  p.body = body;
  p.t_s.reserve(static_cast<std::size_t>(intervals) + 1);
  p.points_m.reserve(static_cast<std::size_t>(intervals) + 1);
  const auto sample = [&](double t_s) {
    const Eigen::Vector4d v = spline.at(t_s).value;
    p.t_s.push_back(t_s);
    p.points_m.push_back({to_micrometre(v[0]), to_micrometre(v[1]), to_micrometre(v[2])});
  };
  // k / 10, not k * 0.1: the times are then the shortest decimals (0.3, not 0.30000000000000004).
  const bool coarse = intervals == kPathIntervalsMax;
  for (int k = 0; k < intervals; ++k) {
    const double t = coarse ? end_s * k / intervals : k / kPathSamples_per_s;
    if (t < end_s) sample(t);
  }
  sample(end_s);
  return p;
}

ReplayHeader replay_header(const Simulation& sim) {
  const auto& s = sim.scenario();
  const assembly::ModuleGeometry g = assembly::module_geometry(s.module);
  ReplayHeader h;
  h.scenario = s.name;
  h.seed = s.sim.seed;
  h.level = s.assembly.level;
  h.modules = sim.module_count();
  h.record_rate_hz = s.sim.record_rate_hz;
  h.duration_s = s.sim.duration_s;
  h.module_edge_m = g.module_edge_m;
  h.submodule_edge_m = g.submodule_edge_m;
  h.rotor_radius_m = s.module.rotor.radius_m;
  for (int k = 0; k < 4; ++k) {
    for (int c = 0; c < 3; ++c) {
      h.rotor_hub_m[k][c] = g.rotors[k].pos_B[c];
      h.rotor_axis[k][c] = g.rotors[k].axis_B[c];
    }
    h.rotor_spin[k] = g.rotors[k].spin;
  }
  h.rotor_speed_max_rad_s = s.module.rotor.speed_max_rad_s;
  for (const auto& p : s.payloads) h.payloads.push_back({p.name, p.mass_kg, p.module, p.vertex});
  for (const auto& o : s.obstacles) h.obstacles.push_back(replay_obstacle(o));
  // Initial body i is body i of the frames (docs/replay-format.md).
  for (std::size_t i = 0; i < s.initial.size(); ++i) {
    const scenario::InitialBody& init = s.initial[i];
    if (init.path == scenario::Path::Spline && !init.waypoints.empty())
      h.planned_paths.push_back(planned_path(static_cast<int>(i), init));
  }
  // outputs.latch_loads: every frame's member forces (docs/structure.md), for `render --layer forces`.
  h.member_forces = s.outputs.latch_loads;
  return h;
}
}  // namespace

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> columns = {
      "t_s",        "body",         "x_m",          "y_m",          "z_m",          "roll_deg",
      "pitch_deg",  "yaw_deg",      "vx_m_s",       "vy_m_s",       "vz_m_s",       "p_rad_s",
      "q_rad_s",    "r_rad_s",      "ref_x_m",      "ref_y_m",      "ref_z_m",      "ref_yaw_deg",
      "thrust_cmd_N", "thrust_max_N", "weight_N",   "rotor_speed_min_rad_s", "rotor_speed_mean_rad_s",
      "rotor_speed_max_rad_s", "saturated", "rotors_failed", "rotors_degraded", "rotors_undetected"};
  return columns;
}

const std::vector<std::string>& run_output_names() {
  static const std::vector<std::string> names = {"timeseries.csv", "events.jsonl", "replay.ftr",
                                                 "latch_loads.csv", "scenario.resolved.yaml", "model.json",
                                                 std::string(kProfileOutputName), "plan.json", "planned.yaml",
                                                 "summary.json"};
  return names;
}

namespace {

namespace fs = std::filesystem;

// Makes `dir` and its missing parents; returns the ones it made, outermost first.
std::vector<std::string> make_folders(const std::string& dir) {
  std::vector<fs::path> missing;
  std::error_code ec;
  for (fs::path p = fs::path(dir).lexically_normal(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    missing.push_back(p);
    if (!p.has_relative_path() || p == p.parent_path()) break;
  }
  std::vector<std::string> made;
  for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
    if (!fs::create_directory(*it, ec) && ec) {
      for (auto back = made.rbegin(); back != made.rend(); ++back) fs::remove(*back, ec);
      throw std::runtime_error(dir + ": cannot create folder: " + ec.message());
    }
    made.push_back(it->string());
  }
  return made;
}

}  // namespace

RunRecorder::RunRecorder(const std::string& dir, const Simulation& sim) : dir_(dir) {
  created_folders_ = make_folders(dir_);
  remove_stale_temporaries(dir_, run_output_names());
  timeseries_ = std::make_unique<StagedFile>(dir_ + "/timeseries.csv");
  events_ = std::make_unique<StagedFile>(dir_ + "/events.jsonl");
  replay_ = std::make_unique<ReplayWriter>(dir_ + "/replay.ftr", replay_header(sim));
  std::string header;
  for (const auto& c : timeseries_columns()) header += (header.empty() ? "" : ",") + c;
  timeseries_->write(header + "\n");
  if (sim.scenario().outputs.latch_loads) {
    latch_ = std::make_unique<LatchLoads>(sim.scenario());
    // A continued run: the totals the saved run had reached, its record at this step counted once.
    if (sim.restored_at_step() >= 0) latch_->resume(sim.restored_latch_totals(), sim.restored_at_step());
    latch_file_ = std::make_unique<StagedFile>(dir_ + "/latch_loads.csv");
    latch_file_->write("t_s,body,port,module_a,module_b,fx_N,fy_N,fz_N,axial_max_N\n");
  }
  pose7_.resize(7 * static_cast<std::size_t>(sim.module_count()));
  body_of_module_.resize(static_cast<std::size_t>(sim.module_count()));
  speeds_.resize(sim.rotors().size());
  flags_.resize(sim.rotors().size());
}

RunRecorder::~RunRecorder() {
  if (finished_) return;
  // The temporaries first (their owners remove them), then the folders this run made, if empty.
  timeseries_.reset();
  events_.reset();
  latch_file_.reset();
  replay_.reset();
  whole_files_.clear();
  std::error_code ec;
  for (auto it = created_folders_.rbegin(); it != created_folders_.rend(); ++it)
    if (!fs::remove(*it, ec)) break;  // not empty (or gone): its parents are not empty either
}

void RunRecorder::add_file(const std::string& name, const std::string& contents) {
  whole_files_.push_back(std::make_unique<StagedFile>(dir_ + "/" + name));
  whole_files_.back()->write(contents);
}

void RunRecorder::record(const Simulation& sim) {
  const double t = sim.time_s();
  const RotorBank& bank = sim.rotors();
  const RotorState& rotors = sim.rotor_state();
  const double k_T = sim.scenario().module.rotor.k_thrust_N_per_rad2s2;
  for (int b = 0; b < sim.body_count(); ++b) {
    const BodyDesign& body = sim.body(b);
    const BodyFlight& flight = sim.flight(b);
    const BodyState s = sim.body_state(b);
    const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
    const Eigen::Vector3d p = sim.body_position_W(b), rpy = rpy_deg(R), omega_B = R.transpose() * s.omega_W;
    double w_min = 1e300, w_max = 0, w_sum = 0, thrust_max = 0;
    int failed = 0, degraded = 0, undetected = 0;
    for (std::size_t i = body.rotor_begin; i < body.rotor_end; ++i) {
      const double w = rotors.speed_rad_s[i];
      w_min = std::min(w_min, w);
      w_max = std::max(w_max, w);
      w_sum += w;
      const double top = rotors.upper_rad_s[i];
      thrust_max += body.model.rotors[i - body.rotor_begin].efficiency * k_T * top * top * rotors.thrust_factor[i];
      failed += rotors.fault[i] == kFaultOff || rotors.fault[i] == kFaultStuck;
      degraded += rotors.fault[i] == kFaultDegraded;
      undetected += rotors.fault[i] != rotors.known[i];
    }
    const std::size_t n = body.rotor_end - body.rotor_begin;
    const Setpoint& sp = flight.setpoint;
    row_.clear();
    fmt::format_to(std::back_inserter(row_), "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                   t, body.id.value, p.x(), p.y(), p.z(), rpy.x(), rpy.y(), rpy.z(), s.velocity_W.x(), s.velocity_W.y(),
                   s.velocity_W.z(), omega_B.x(), omega_B.y(), omega_B.z(), sp.position_W.x(), sp.position_W.y(),
                   sp.position_W.z(), sp.yaw_rad * kRadToDeg, flight.wrench_cmd[0], thrust_max,
                   body.model.mass_kg() * kGravity, w_min, w_sum / static_cast<double>(n), w_max,
                   flight.saturated ? 1 : 0, failed, degraded, undetected);
    timeseries_->write(row_);
  }
  sim.module_poses(pose7_, body_of_module_);
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const std::size_t id = static_cast<std::size_t>(bank.rotor_id()[i]);
    speeds_[id] = rotors.speed_rad_s[i];
    const std::uint8_t fault = rotors.fault[i];
    flags_[id] = static_cast<std::uint8_t>((fault == kFaultOff ? kRotorFailed : 0) | (fault == kFaultStuck ? kRotorStuck : 0) |
                                           (fault == kFaultDegraded ? kRotorDegraded : 0) |
                                           (fault != rotors.known[i] ? kRotorUndetected : 0));
  }
  for (int b = 0; b < sim.body_count(); ++b) {
    if (!sim.flight(b).saturated) continue;
    for (std::size_t i = sim.body(b).rotor_begin; i < sim.body(b).rotor_end; ++i)
      flags_[static_cast<std::size_t>(bank.rotor_id()[i])] |= kRotorSaturated;
  }
  if (latch_) latch_->compute(sim);
  replay_->write_frame(t, pose7_, body_of_module_, speeds_, flags_);
  if (!latch_) return;
  replay_->write_member_forces(latch_->member_forces_N());
  for (const LatchLoadRow& r : latch_->rows()) {
    row_.clear();
    fmt::format_to(std::back_inserter(row_), "{},{},{},{},{},{},{},{},{}\n", t, r.body.value, r.port, r.module_a, r.module_b,
                   r.force_W.x(), r.force_W.y(), r.force_W.z(), r.axial_max_N);
    latch_file_->write(row_);
  }
}

void RunRecorder::events(Simulation& sim) {
  for (const Event& e : sim.take_events()) {
    const std::string line = event_json(e);
    events_->write(line + "\n");
    // The replay stores events as JSON values: the same line parsed (numbers round-trip exactly).
    replay_->write_event(event_time_s(e), nlohmann::json::parse(line));
  }
}

nlohmann::json run_summary(const Simulation& sim) {
  const auto& s = sim.scenario();
  nlohmann::json j;
  j["scenario"] = s.name;
  j["source"] = s.source;
  j["seed"] = s.sim.seed;
  j["duration_s"] = sim.time_s();
  j["steps"] = sim.steps();
  j["status"] = status_name(sim.status());
  j["final_position_error_m"] = sim.position_error_m();
  j["max_tilt_deg"] = sim.max_tilt_deg();
  j["max_yaw_rate_deg_s"] = sim.max_yaw_rate_deg_s();
  j["rotor_energy_J"] = sim.rotor_state().shaft_energy_J;
  j["bodies"] = sim.body_count();
  j["modules"] = sim.module_count();
  j["rotors"] = sim.rotors().size();
  // Docking: whether the target assembly exists with every module latched in its slot, and how
  // close the modules are to their slots of the target placed on the body holding module 0.
  const Simulation::SlotErrors slots = sim.slot_errors();
  j["assembled"] = sim.assembled();
  j["modules_in_slot"] = slots.modules_in_slot;
  j["max_slot_error_m"] = slots.max_error_m;
  j["max_slot_attitude_error_deg"] = slots.max_attitude_error_deg;
  j["merges"] = sim.merges();
  j["captures_failed"] = sim.captures_failed();
  j["retries"] = sim.retries();
  j["collisions"] = sim.collisions();
  // The merge that completed the target assembly (null while it is not complete).
  if (const std::optional<double> t = sim.assembled_at_s()) j["assembly_time_s"] = *t;
  else j["assembly_time_s"] = nullptr;
  // Take-off and landing: bodies that crashed during the run, bodies resting on the ground at its end.
  j["bodies_crashed"] = sim.bodies_crashed();
  j["bodies_landed"] = sim.bodies_landed();
  return j;
}

nlohmann::json RunRecorder::finish(Simulation& sim, const nlohmann::json& more) {
  events(sim);
  nlohmann::json summary = run_summary(sim);
  if (latch_) {
    // Over every record: the largest latch and member forces, and how far the measured motion
    // and the modelled loads disagreed (docs/structure.md).
    // null where nothing was solved (and where a load was not finite: JSON has no NaN).
    const bool any = latch_->solves() > 0;
    summary["latch_load_solves"] = latch_->solves();
    summary["max_latch_force_N"] = any ? nlohmann::json(latch_->max_latch_force_N()) : nlohmann::json(nullptr);
    summary["max_member_force_N"] = any ? nlohmann::json(latch_->max_member_force_N()) : nlohmann::json(nullptr);
    summary["max_latch_load_residual_N"] = any ? nlohmann::json(latch_->max_residual_N()) : nlohmann::json(nullptr);
  }
  for (const auto& [key, value] : more.items()) summary[key] = value;
  StagedFile summary_file(dir_ + "/summary.json");
  // A file name that is not UTF-8 (Linux allows any bytes) is written with U+FFFD, not refused.
  summary_file.write(summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  // Everything is complete before the first rename. The old summary.json goes first and the new
  // one comes last, so that a summary.json is there only beside the outputs of its own run.
  std::error_code ec;
  fs::remove(dir_ + "/summary.json", ec);
  if (ec) throw std::runtime_error(dir_ + "/summary.json: cannot replace: " + ec.message());
  std::vector<std::string> written = {"timeseries.csv", "events.jsonl", "replay.ftr", "summary.json"};
  replay_->finish(std::string(status_name(sim.status())));
  timeseries_->commit();
  events_->commit();
  if (latch_file_) {
    latch_file_->commit();
    written.push_back("latch_loads.csv");
  }
  for (auto& f : whole_files_) {
    f->commit();
    written.push_back(fs::path(f->path()).filename().string());
  }
  for (const std::string& name : run_output_names())
    if (std::find(written.begin(), written.end(), name) == written.end()) fs::remove(dir_ + "/" + name, ec);
  summary_file.commit();
  finished_ = true;
  return summary;
}

}  // namespace ftasim::engine
