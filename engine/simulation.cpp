// Simulation: compiling the scenario's bodies and running the staged step.
#include "engine/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Geometry>
#include <fmt/core.h>

#include <numbers>
#include <set>
#include <utility>

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "engine/demand.h"
#include "engine/drag.h"
#include "engine/state_hash.h"
#include "engine/merge.h"

namespace ftasim::engine {

namespace {
// The merged body follows the receiving body's script, its waypoints moved from the receiving
// body's frame G to the merged group's (a fixed offset in body axes, turned by each yaw).
scenario::InitialBody merged_script(const scenario::Scenario& scenario, const scenario::InitialBody& receiving,
                                    const BodyModel& receiving_model, const BodyModel& merged) {
  const assembly::ModuleGeometry geometry = assembly::module_geometry(scenario.module);
  const Eigen::Vector3d offset_B =
      group_offset_lattice(receiving_model.level, receiving_model.first_module, merged.level, merged.first_module)
          .position(geometry.submodule_circumradius_m);
  scenario::InitialBody spec = receiving;
  spec.level = merged.level;
  spec.first_module = merged.first_module;
  const auto shift = [&](std::array<double, 3>& p, double yaw_deg) {
    const Eigen::Vector3d q = Eigen::Vector3d(p[0], p[1], p[2]) +
                              Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()) * offset_B;
    p = {q.x(), q.y(), q.z()};
  };
  shift(spec.position_m, spec.rpy_deg[2]);
  for (auto& w : spec.waypoints) shift(w.position_m, spec.guidance == scenario::Guidance::Attitude ? w.rpy_deg[2] : w.yaw_deg);
  return spec;
}
}  // namespace

Simulation::Simulation(const scenario::Scenario& scenario, int threads) : Simulation(scenario, threads, Unstarted{}) {
  start();
}

Simulation::Simulation(const scenario::Scenario& scenario, int threads, Unstarted)
    : scenario_(scenario),
      dt_s_(1.0 / scenario.sim.physics_rate_hz),
      control_every_(std::llround(scenario.sim.physics_rate_hz / scenario.sim.control_rate_hz)),
      record_every_(std::llround(scenario.sim.physics_rate_hz / scenario.sim.record_rate_hz)),
      total_steps_(std::llround(scenario.sim.duration_s * scenario.sim.physics_rate_hz)),
      world_(std::make_unique<PhysicsWorld>(1.0 / scenario.sim.physics_rate_hz)),
      executor_(threads) {}

void Simulation::start() {
  const double control_dt = dt_s_ * static_cast<double>(control_every_);
  for (const auto& init : scenario_.initial) {
    BodyModel model = compile_body(scenario_, init);
    const BodyState start = initial_state(model, init);
    FTASIM_DEMAND(start.com_W.allFinite() && start.velocity_W.allFinite() && start.omega_W.allFinite() &&
                      std::abs(start.q_WB.squaredNorm() - 1.0) < 1e-12,
                  "a body starts in a finite state with a unit quaternion (the loader's ranges)");
    const int world_index = world_->add_body(model, start, scenario_.assembly.representation);
    bodies_.push_back(make_body_runtime(scenario_, init, std::move(model), world_index, rotors_, control_dt));
    if (init.on_ground) {
      bodies_.back().phase = BodyPhase::Resting;
      bodies_.back().rest_z_m = init.position_m[2];
    }
    bodies_.back().id = next_body_id_;
    ++next_body_id_.value;
    module_count_ += static_cast<int>(bodies_.back().model.modules.size());
  }
  states_.resize(bodies_.size());
  find_docking_candidates();
  plan_parallel_work();
  events_.emplace_back(event::Start{0.0, bodies_.size(), static_cast<std::size_t>(module_count_), rotors_.size()});
  // Start with the rotors at the speeds that hold the body's weight, as a flight starts from
  // hover: the first control step then only corrects, it does not spin up from rest.
  sense();
  guide();
  control();
  rotors_.hold_commands();
}

int Simulation::index_of(BodyId id) const {
  const auto it = std::find_if(bodies_.begin(), bodies_.end(), [&](const BodyRuntime& b) { return b.id == id; });
  FTASIM_DEMAND(it != bodies_.end(), "a BodyId names a body flying now (ids are never reused: one kept across a merge names none)");
  return static_cast<int>(it - bodies_.begin());
}

Eigen::Vector3d Simulation::body_position_W(int b) const { return engine::body_position_W(bodies_[b], states_[b]); }

void Simulation::step() {
  if (done_) return;
  // states_ hold the state at the start of this step: read at the end of the last one.
  if (steps_ % control_every_ == 0) {
    {
      StageTimer t(profile_, Stage::Guide);
      guide();
    }
    StageTimer t(profile_, Stage::Control);
    control();
  }
  {
    StageTimer t(profile_, Stage::Rotors);
    apply_loads();
  }
  {
    StageTimer t(profile_, Stage::Integrate);
    integrate();
  }
  {
    StageTimer t(profile_, Stage::Sense);
    sense();
  }
  {
    StageTimer t(profile_, Stage::Monitor);
    monitor();
  }
  if (done_ || docking_.empty()) return;
  StageTimer t(profile_, Stage::Dock);
  dock();
}

void Simulation::plan_parallel_work() {
  const std::size_t n = bodies_.size();
  rotor_blocks_.clear();
  first_block_.assign(n, 0);
  links_.assign(n, 0);
  energy_slot_.assign(n + 1, 0);
  for (std::size_t b = 0; b < n; ++b) {
    const BodyRuntime& body = bodies_[b];
    const bool links = world_->has_links(body.world_index);
    links_[b] = links ? 1 : 0;
    energy_slot_[b + 1] = energy_slot_[b] + (links ? body.model.modules.size() : 1);
    first_block_[b] = rotor_blocks_.size();
    if (links || body.rotor_count() <= kRotorBlock) continue;
    for (std::size_t i = body.rotor_begin; i < body.rotor_end; i += kRotorBlock)
      rotor_blocks_.push_back({b, i, std::min(i + kRotorBlock, body.rotor_end)});
  }
  block_sums_.resize(rotor_blocks_.size());
  energy_J_.assign(energy_slot_[n], 0.0);
  load_force_W_.assign(energy_slot_[n], Eigen::Vector3d::Zero());
  load_torque_W_.assign(energy_slot_[n], Eigen::Vector3d::Zero());
  took_over_.assign(n, 0);
  tilt_deg_.assign(n, 0.0);
  near_slot_.assign(docking_.size(), 0);
  rotors_.prepare(dt_s_);  // the lag factors, once: advance_sums then runs on many threads at once
}

void Simulation::sense() {
  // On this thread, not in parallel: Bullet's step just wrote these bodies on this thread, and
  // reading them from another core moves their cache lines there and back again for the next
  // Bullet step (measured with 1024 free bodies: sense 28 -> 93 us, Bullet's step 419 -> 545 us).
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    BodyRuntime& body = bodies_[b];
    if (body.approach_stale) {
      const GroundContact& g = world_->ground_contact(body.world_index);
      if (g.pushed || g.near()) {
        body.approach = states_[b];  // the state before this step: the last one without a push
        body.approach_stale = false;
      }
    }
    states_[b] = world_->state(body.world_index);
    // A finite attitude that is not a unit quaternion is ftasim's bug (Bullet renormalises every
    // step); a NaN fails the comparison and passes, as a non-finite state is the flight's own
    // outcome (monitor: diverged).
    const Eigen::Quaterniond& q = states_[b].q_WB;
    FTASIM_DEMAND(!(std::abs(q.squaredNorm() - 1.0) >= 1e-9), "every body's attitude is a unit quaternion");
  }
}

void Simulation::guide() {
  const double t = time_s();
  profile_.note_threads(Stage::Guide, executor_.for_each(bodies_.size(), kLightGrain, [&](std::size_t bi) {
    took_over_[bi] = guide_body(bodies_[bi], t) ? 1 : 0;
  }));
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi)
    if (took_over_[bi])  // one event as each waypoint takes over, the first one included
      events_.emplace_back(event::Waypoint{t, bodies_[bi].id, bodies_[bi].waypoint});
  // A landing waypoint: from its t_s the reference descends straight down at half the landing
  // speed (a touchdown well inside the landing envelope), until the body rests and idles.
  const double descent_m_s = 0.5 * scenario_.sim.landing_speed_m_s;
  for (BodyRuntime& b : bodies_) {
    if (b.waypoint == BodyRuntime::kNoWaypoint) continue;
    const scenario::Waypoint& w = b.spec->waypoints[b.waypoint];
    if (!w.land || t < w.t_s) continue;
    // Down, it stays where it rests (the reference no longer sinks into the ground).
    const double z = b.phase == BodyPhase::Resting ? b.rest_z_m : w.position_m[2] - descent_m_s * (t - w.t_s);
    b.setpoint.position_W = Eigen::Vector3d(w.position_m[0], w.position_m[1], z);
    b.setpoint.velocity_W = Eigen::Vector3d(0.0, 0.0, b.phase == BodyPhase::Resting ? 0.0 : -descent_m_s);
  }
  // A body backing off after a failed capture heads for its stand-off point, straight out from
  // its slot along the slot axis, moving with the receiving body (aiming one capture gap beyond
  // it, so that it gets there in finite time). Once there it flies back in along a straight line
  // to its script's target at the approach speed, and may be captured again.
  const auto& spec = scenario_.docking;
  if (active_pairs_ == 0) return;  // no body backing off or retrying: nothing to override
  for (Docking& d : docking_) {
    const int arriving = d.pair.arriving == 0 ? d.body_a : d.body_b;
    const int receiving = d.pair.arriving == 0 ? d.body_b : d.body_a;
    BodyRuntime& b = bodies_[arriving];
    if (d.latch.backing_off()) {
      const BodyState& r = states_[receiving];
      b.setpoint.position_W = body_position_W(receiving) +
                              r.q_WB * (d.pair.slot_offset_m + (spec.standoff_m + spec.capture_gap_m) * d.pair.axis);
      b.setpoint.velocity_W.setZero();
      continue;
    }
    if (std::isnan(d.retry_since_s)) continue;
    // The first guide after the back-off rebuilt the script's setpoint: that is the target.
    if (!d.retry_target_W) d.retry_target_W = b.setpoint.position_W;
    const Eigen::Vector3d to_target = *d.retry_target_W - d.retry_from_W;
    const double travelled_m = (t - d.retry_since_s) * spec.approach_speed_m_s;
    if (travelled_m >= to_target.norm()) {
      d.retry_since_s = std::numeric_limits<double>::quiet_NaN();  // arrived: the script alone again
      --active_pairs_;
      b.setpoint.position_W = *d.retry_target_W;
      b.setpoint.velocity_W.setZero();
      continue;
    }
    const Eigen::Vector3d direction = to_target.normalized();
    b.setpoint.position_W = d.retry_from_W + travelled_m * direction;
    b.setpoint.velocity_W = spec.approach_speed_m_s * direction;
  }
}

void Simulation::control() {
  const auto& table = scenario_.sim.rotor_commands;
  if (!table.empty()) {
    // Open loop: the row in force at this time, held until the next row.
    const double t = time_s();
    const auto row_it = std::upper_bound(table.t_s.begin(), table.t_s.end(), t + 1e-12);
    if (row_it == table.t_s.begin()) return;  // before the first row: keep the start speeds
    const std::size_t row = static_cast<std::size_t>(row_it - table.t_s.begin()) - 1;
    for (std::size_t i = 0; i < rotors_.size(); ++i)
      rotors_.set_command(i, table.speed_rad_s[row * table.rotors + static_cast<std::size_t>(rotors_.rotor_id()[i])]);
    return;
  }
  // Each body's controller and allocation write its own runtime and its own rotors' commands.
  profile_.note_threads(Stage::Control, executor_.for_each(bodies_.size(), 1, [&](std::size_t bi) {
    BodyRuntime& b = bodies_[bi];
    if (b.phase == BodyPhase::Crashed) return;  // its rotors are stopped
    if (idles(b)) {
      if (!b.idling) {  // the integrators would wind up against the ground
        if (b.pid) b.pid->reset();
        if (b.lqr) b.lqr->reset();
        b.idling = true;
        b.wrench_cmd.setZero();
        b.saturated = false;
      }
      for (std::size_t i = b.rotor_begin; i < b.rotor_end; ++i) rotors_.set_command(i, rotors_.lower_rad_s()[i]);
      return;
    }
    b.idling = false;
    control_body(b, states_[bi], rotors_);
  }));
}

bool Simulation::idles(const BodyRuntime& b) const {
  if (b.phase != BodyPhase::Resting) return false;
  // On a landing waypoint, or with the reference not (yet) above where it rests: a take-off
  // starts once the reference rises 1 cm above that.
  if (b.waypoint != BodyRuntime::kNoWaypoint && b.spec->waypoints[b.waypoint].land) return true;
  return b.setpoint.position_W.z() <= b.rest_z_m + 0.01;
}

int Simulation::bodies_landed() const {
  return static_cast<int>(std::count_if(bodies_.begin(), bodies_.end(),
                                        [](const BodyRuntime& b) { return b.phase == BodyPhase::Resting; }));
}

void Simulation::apply_loads() {
  // The rotor blocks of large bodies first, each on its own (RotorBlock).
  if (!rotor_blocks_.empty())
    profile_.note_threads(Stage::Rotors, executor_.for_each(rotor_blocks_.size(), 1, [&](std::size_t k) {
      const RotorBlock& r = rotor_blocks_[k];
      block_sums_[k] = rotors_.advance_sums(r.begin, r.end, dt_s_);
    }));
  // On one thread each body's loads go straight into Bullet and its energy into the sum, in body
  // order as the slots would give them: the slots cost a single-threaded run 3 % (measured).
  const bool direct = executor_.threads() == 1;
  const auto put = [&](std::size_t bi, std::size_t m, double energy_J, const Eigen::Vector3d& force_W,
                       const Eigen::Vector3d& torque_W) {
    const std::size_t slot = energy_slot_[bi] + m;
    if (!direct) {
      energy_J_[slot] = energy_J;
      load_force_W_[slot] = force_W;
      load_torque_W_[slot] = torque_W;
      return;
    }
    rotors_.add_shaft_energy(energy_J);
    const int w = bodies_[bi].world_index;
    if (links_[bi])
      world_->apply_to_module(w, static_cast<int>(m), force_W, torque_W);
    else
      world_->apply(w, force_W, torque_W);
  };
  profile_.note_threads(Stage::Rotors, executor_.for_each(bodies_.size(), 16, [&](std::size_t bi) {
    const BodyRuntime& b = bodies_[bi];
    const BodyState& s = states_[bi];
    if (!links_[bi]) {
      // All rotors of the body summed into one wrench: one Bullet call per body, not per rotor.
      const Eigen::Matrix3d R_BW = s.q_WB.conjugate().toRotationMatrix();
      const Eigen::Vector3d omega_B = R_BW * s.omega_W;
      const Eigen::Vector3d velocity_B = R_BW * s.velocity_W;
      RotorSums sums;
      if (b.rotor_count() <= kRotorBlock) {
        sums = rotors_.advance_sums(b.rotor_begin, b.rotor_end, dt_s_);
      } else {
        const std::size_t first = first_block_[bi];
        sums = block_sums_[first];
        for (std::size_t k = first + 1; k < rotor_blocks_.size() && rotor_blocks_[k].body == bi; ++k) sums.add(block_sums_[k]);
      }
      const Wrench rotor = sums.total(omega_B);
      const Wrench air = body_drag(b.model.module_centres_B, scenario_.module.drag, velocity_B, omega_B);
      put(bi, 0, sums.energy_J(dt_s_), s.q_WB * (rotor.force_B + air.force_B), s.q_WB * (rotor.torque_B + air.torque_B));
      return;
    }
    // Links: each module's own rotors and drag act on its own link, so that joint loads are real.
    const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
    const Eigen::Vector3d omega_B = R_WB.transpose() * s.omega_W;
    const Eigen::Vector3d velocity_B = R_WB.transpose() * s.velocity_W;
    for (std::size_t m = 0; m < b.model.modules.size(); ++m) {
      const std::size_t first = b.rotor_begin + 4 * m;
      const RotorSums sums = rotors_.advance_sums(first, first + 4, dt_s_);
      const Wrench rotor = sums.total(omega_B);
      const Wrench drag = body_drag(std::span(&b.model.module_centres_B[m], 1), scenario_.module.drag, velocity_B, omega_B);
      const Eigen::Vector3d force = rotor.force_B + drag.force_B;
      // advance and body_drag give moments about the body's com; the link wants its own com.
      const Eigen::Vector3d torque = rotor.torque_B + drag.torque_B - b.model.module_mass_B[m].com_m.cross(force);
      put(bi, m, sums.energy_J(dt_s_), R_WB * force, R_WB * torque);
    }
  }));
  if (!direct) {
    // Into Bullet on this thread (see sense): one call per body, or per module of a links body.
    for (std::size_t bi = 0; bi < bodies_.size(); ++bi) {
      const std::size_t slot = energy_slot_[bi];
      const int w = bodies_[bi].world_index;
      if (!links_[bi]) {
        world_->apply(w, load_force_W_[slot], load_torque_W_[slot]);
        continue;
      }
      for (std::size_t m = 0; m < bodies_[bi].model.modules.size(); ++m)
        world_->apply_to_module(w, static_cast<int>(m), load_force_W_[slot + m], load_torque_W_[slot + m]);
    }
    // The shaft energy in body order (and module order within a links body), as one loop would add it.
    for (const double e : energy_J_) rotors_.add_shaft_energy(e);
  }
  // The soft pull of every capture, equal and opposite on the pair (docking.h).
  if (active_pairs_ == 0) return;
  if (scenario_.docking.pull == scenario::PullModel::Constraint) {
    // A Bullet constraint for each capture, from the step after the capture to the step after
    // its release, as the wrench below. It is made with the capture event (dock(); after a
    // merge, for a capture the merged body inherited, with the new slot) and removed here.
    for (Docking& d : docking_) {
      const bool captured = d.latch.state() == LatchState::Captured;
      const bool live = world_->has_pull(d.pull);
      FTASIM_DEMAND(!captured || live, "every captured pair has its pull constraint");
      if (!captured && d.pull.valid()) {
        if (live) world_->remove_pull(d.pull);
        d.pull = kNoPull;
      }
    }
    return;
  }
  for (const Docking& d : docking_) {
    if (d.latch.state() != LatchState::Captured) continue;
    const CouplingWrench w = coupling_wrench(d.pair, bodies_[d.body_a].model, states_[d.body_a], bodies_[d.body_b].model,
                                             states_[d.body_b], scenario_.docking);
    world_->apply(bodies_[d.body_a].world_index, w.force_W[0], w.torque_W[0]);
    world_->apply(bodies_[d.body_b].world_index, w.force_W[1], w.torque_W[1]);
  }
}

void Simulation::integrate() {
  world_->step();
  ++steps_;
  if (steps_ >= total_steps_)
    stop(bodies_crashed_ > 0 ? RunStatus::Crashed : RunStatus::Ok, -1, "the planned duration was reached");
}

void Simulation::stop(RunStatus status, int body, std::string why) {
  if (done_) return;
  status_ = status;
  done_ = true;
  // The last event of every run: why it ended (no body when none caused it).
  events_.emplace_back(
      event::End{time_s(), status, body < 0 ? kNoBody : bodies_[static_cast<std::size_t>(body)].id, std::move(why)});
}

void Simulation::monitor() {
  const auto& sim = scenario_.sim;
  profile_.note_threads(Stage::Monitor, executor_.for_each(bodies_.size(), kLightGrain, [&](std::size_t bi) {
    tilt_deg_[bi] = tilt_deg(states_[bi].q_WB);
  }));
  for (std::size_t bi = 0; bi < bodies_.size() && !done_; ++bi) {
    const BodyState& s = states_[bi];
    const int b = static_cast<int>(bi);
    BodyRuntime& body = bodies_[bi];
    if (!s.com_W.allFinite() || !s.velocity_W.allFinite() || s.com_W.norm() > 1e4) {
      stop(RunStatus::Diverged, b, "the state left the finite range");
      return;
    }
    if (body.phase == BodyPhase::Crashed) continue;
    // Every collider of the body counts (a links body touches with any module).
    const GroundContact ground = world_->ground_contact(body.world_index);
    // A flying body meets the ground when the solver first pushes it (Bullet brakes a body that
    // would pass the ground within the step) or it is there; resting ends only once it is clear.
    if (body.phase == BodyPhase::Flying && (ground.pushed || ground.distance_m <= 0.0)) {
      // The touching point's downward speed before the ground pushed (BodyRuntime::approach).
      const BodyState& a = body.approach;
      const double speed = std::max(0.0, -(a.velocity_W + a.omega_W.cross(ground.point_W - s.com_W)).z());
      const double tilt = tilt_deg(a.q_WB);
      if (speed <= sim.landing_speed_m_s && tilt <= sim.landing_tilt_deg) {
        body.phase = BodyPhase::Resting;
        body.rest_z_m = body_position_W(b).z();
        events_.emplace_back(event::Landed{time_s(), body.id, speed, tilt});
      } else {
        crash(b, speed, tilt);
        continue;
      }
    } else if (body.phase == BodyPhase::Resting && !ground.touching && !ground.pushed) {
      body.phase = BodyPhase::Flying;
      events_.emplace_back(event::TookOff{time_s(), body.id});
    }
    if (!ground.pushed) {
      if (ground.near()) body.approach = s;
      body.approach_stale = !ground.near();
    }
    const double tilt = tilt_deg_[bi];
    max_tilt_deg_ = std::max(max_tilt_deg_, tilt);
    if (tilt > 90.0) {
      stop(RunStatus::LostControl, b, fmt::format("tilt {:.0f} deg", tilt));
      return;
    }
  }
}

void Simulation::crash(int b, double speed_m_s, double tilt_deg) {
  BodyRuntime& body = bodies_[static_cast<std::size_t>(b)];
  body.phase = BodyPhase::Crashed;
  ++bodies_crashed_;
  for (std::size_t i = body.rotor_begin; i < body.rotor_end; ++i) rotors_.stop(i);
  body.wrench_cmd.setZero();
  body.saturated = false;
  events_.emplace_back(event::Crashed{time_s(), body.id, speed_m_s, tilt_deg});
  // Its docking pairs go: a crashed body docks no more (a capture's pull, its collisions off).
  std::vector<Docking> kept;
  for (Docking& d : docking_) {
    if (d.body_a != b && d.body_b != b) {
      kept.push_back(std::move(d));
      continue;
    }
    if (world_->has_pull(d.pull)) world_->remove_pull(d.pull);
    if (!d.colliding) world_->set_pair_collision(bodies_[d.body_a].world_index, bodies_[d.body_b].world_index, true);
  }
  docking_ = std::move(kept);
  near_slot_.assign(docking_.size(), 0);
  active_pairs_ = static_cast<int>(std::count_if(docking_.begin(), docking_.end(), [](const Docking& d) { return d.active(); }));
  const bool any_flying = std::any_of(bodies_.begin(), bodies_.end(),
                                      [](const BodyRuntime& o) { return o.phase != BodyPhase::Crashed; });
  if (scenario_.sim.stop_on_crash || !any_flying)
    stop(RunStatus::Crashed, b, fmt::format("ground contact at {:.2f} m/s", speed_m_s));
}

double Simulation::position_error_m() const {
  double worst = 0.0;
  for (int b = 0; b < body_count(); ++b) {
    if (bodies_[b].phase == BodyPhase::Crashed) continue;  // it lies where it fell, whatever its reference
    const Eigen::Vector3d error = body_position_W(b) - bodies_[b].setpoint.position_W;
    // Attitude guidance holds the altitude only: x and y drift by design.
    const bool altitude_only = bodies_[b].setpoint.guidance == scenario::Guidance::Attitude;
    worst = std::max(worst, altitude_only ? std::abs(error.z()) : error.norm());
  }
  return worst;
}

void Simulation::module_poses(std::span<double> pose7, std::span<std::uint16_t> body_of_module) const {
  for (int bi = 0; bi < body_count(); ++bi) {
    const BodyRuntime& b = bodies_[bi];
    const BodyState& s = states_[bi];
    for (std::size_t m = 0; m < b.model.modules.size(); ++m) {
      const std::size_t id = static_cast<std::size_t>(b.model.modules[m].value);
      const Eigen::Vector3d p = s.com_W + s.q_WB * b.model.module_centres_B[m];
      double* out = &pose7[7 * id];
      out[0] = p.x();
      out[1] = p.y();
      out[2] = p.z();
      out[3] = s.q_WB.w();
      out[4] = s.q_WB.x();
      out[5] = s.q_WB.y();
      out[6] = s.q_WB.z();
      body_of_module[id] = static_cast<std::uint16_t>(b.id.value);
    }
  }
}

std::vector<Event> Simulation::take_events() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

void Simulation::find_docking_candidates() {
  // Candidates come from the target assembly's ports (one pass over them, not over all pairs
  // of bodies): two bodies are watched when a port joins them and docking_pair accepts them.
  // Pairs already watched keep their latch state.
  std::vector<Docking> previous;
  previous.swap(docking_);
  const int target = scenario_.assembly.level;
  std::vector<int> body_of_module(static_cast<std::size_t>(assembly::modules_in_level(target)), -1);
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi)
    if (bodies_[bi].phase != BodyPhase::Crashed)
      for (const assembly::ModuleId m : bodies_[bi].model.modules)
        body_of_module[static_cast<std::size_t>(m.value)] = static_cast<int>(bi);
  std::set<std::pair<int, int>> pairs;
  for (const assembly::Port& port : assembly::assembly_ports(target)) {
    const int a = body_of_module[static_cast<std::size_t>(port.module_a.value)];
    const int b = body_of_module[static_cast<std::size_t>(port.module_b.value)];
    if (a >= 0 && b >= 0 && a != b) pairs.insert({std::min(a, b), std::max(a, b)});
  }
  for (const auto& [a, b] : pairs) {
    const std::optional<DockingPair> pair = docking_pair(bodies_[a].model, bodies_[b].model, target);
    if (!pair) continue;
    Docking d;
    d.body_a = a;
    d.body_b = b;
    d.pair = *pair;
    for (const Docking& old : previous)
      if (old.body_a == a && old.body_b == b) {
        d.latch = old.latch;
        d.colliding = old.colliding;
        d.pull = old.pull;
      }
    docking_.push_back(std::move(d));
  }
}

std::array<BodyId, 2> Simulation::pair_ids(int receiving, int arriving) const {
  return {bodies_[static_cast<std::size_t>(receiving)].id, bodies_[static_cast<std::size_t>(arriving)].id};
}

void Simulation::dock() {
  const double t = time_s();
  const auto& spec = scenario_.docking;
  // A free pair farther from its slot than the capture envelope reaches cannot capture: skip
  // the full measure (many free bodies watch many pairs). Free pairs are looked at on control
  // steps only (at 0.15 m/s a body moves 0.3 mm in a 500 Hz period); captures every step.
  const double reach_m = std::hypot(spec.capture_gap_m, spec.capture_lateral_m);
  const bool control_step = steps_ % control_every_ == 0;
  if (!control_step && active_pairs_ == 0) return;
  if (control_step)  // the reach test of every free pair, each its own slot
    profile_.note_threads(Stage::Dock, executor_.for_each(docking_.size(), kLightGrain, [&](std::size_t k) {
      const Docking& d = docking_[k];
      const int arriving = d.pair.arriving == 0 ? d.body_a : d.body_b;
      const int receiving = d.pair.arriving == 0 ? d.body_b : d.body_a;
      const Eigen::Vector3d slot = body_position_W(receiving) + states_[receiving].q_WB * d.pair.slot_offset_m;
      near_slot_[k] = (body_position_W(arriving) - slot).squaredNorm() <= reach_m * reach_m ? 1 : 0;
    }));
  for (std::size_t k = 0; k < docking_.size(); ++k) {
    Docking& d = docking_[k];
    const BodyRuntime& a = bodies_[d.body_a];
    const BodyRuntime& b = bodies_[d.body_b];
    const BodyState& sa = states_[d.body_a];
    const BodyState& sb = states_[d.body_b];
    const int arriving = d.pair.arriving == 0 ? d.body_a : d.body_b;
    const int receiving = d.pair.arriving == 0 ? d.body_b : d.body_a;
    if (d.latch.state() == LatchState::Free && !d.latch.backing_off()) {
      if (!control_step || !near_slot_[k]) continue;
      // An arriving body is drawn into one slot at a time: while another pair holds it
      // captured, its other pairs wait (two pulls towards two slots would fight).
      bool held = false;
      for (const Docking& o : docking_)
        if (&o != &d && o.latch.state() == LatchState::Captured &&
            (o.pair.arriving == 0 ? o.body_a : o.body_b) == arriving)
          held = true;
      if (held) continue;
    }
    const DockingMeasure m = measure(d.pair, a.model, sa, b.model, sb);
    const LatchStep step = d.latch.update(m, t, spec);
    switch (step.event) {
      case LatchEvent::None:
        break;
      case LatchEvent::Captured:
        if (std::isnan(d.retry_since_s)) ++active_pairs_;  // a retry was counted already
        else bodies_[arriving].setpoint_set = false;       // the script again
        d.retry_since_s = std::numeric_limits<double>::quiet_NaN();
        world_->set_pair_collision(a.world_index, b.world_index, false);
        d.colliding = false;
        // The pull is made in the step of its capture event (making it allocates), and acts from
        // the next step on; apply_loads removes it at the release.
        if (spec.pull == scenario::PullModel::Constraint) {
          const int arriving_w = d.pair.arriving == 0 ? a.world_index : b.world_index;
          const int receiving_w = d.pair.arriving == 0 ? b.world_index : a.world_index;
          d.pull = world_->add_pull(arriving_w, receiving_w, slot_pull_def(d.pair, a.model, b.model, spec));
        }
        events_.emplace_back(event::Capture{t, pair_ids(receiving, arriving), m.axial_gap_m, m.lateral_m, m.attitude_deg,
                                         m.closing_speed_m_s});
        break;
      case LatchEvent::Released:
        // The pair stays without collisions until the body has backed off: released where the
        // pull let the two overlap, Bullet would push them apart at once.
        ++captures_failed_;
        events_.emplace_back(event::Release{t, pair_ids(receiving, arriving), step.reason, m.axial_gap_m});
        break;
      case LatchEvent::BackedOff:  // still active: retrying from here
        world_->set_pair_collision(a.world_index, b.world_index, true);
        d.colliding = true;
        bodies_[arriving].setpoint_set = false;  // its script takes over again at the next guide ...
        d.retry_since_s = t;                     // ... approached from here at the approach speed
        d.retry_from_W = body_position_W(arriving);
        d.retry_target_W.reset();
        events_.emplace_back(event::BackedOff{t, pair_ids(receiving, arriving), m.axial_gap_m});
        break;
      case LatchEvent::Latched:
        events_.emplace_back(event::Latch{t, pair_ids(receiving, arriving), m.axial_gap_m, m.lateral_m, m.attitude_deg});
        merge(k);
        return;  // the body list changed: the other pairs are watched again from the next step
    }
  }
}

void Simulation::merge(std::size_t docking_index) {
  const auto started = std::chrono::steady_clock::now();
  const Docking d = docking_[docking_index];
  const int receiving = d.pair.arriving == 0 ? d.body_b : d.body_a;
  const int arriving = d.pair.arriving == 0 ? d.body_a : d.body_b;
  const BodyRuntime& a = bodies_[receiving];
  const BodyRuntime& b = bodies_[arriving];
  const std::array<BodyId, 2> ids_before = pair_ids(receiving, arriving);  // before the list changes
  // Bullet's own states at this instant, just before the merge.
  const BodyState sa = world_->state(a.world_index), sb = world_->state(b.world_index);
  const MergeResult r = merge_bodies(scenario_, a.model, sa, b.model, sb);
  FTASIM_DEMAND(r.state.com_W.allFinite() && r.state.velocity_W.allFinite() && r.state.omega_W.allFinite() &&
                    std::abs(r.state.q_WB.squaredNorm() - 1.0) < 1e-9,
                "a merge of two finite bodies gives a finite body with a unit quaternion");
  world_->remove_body(a.world_index);
  world_->remove_body(b.world_index);
  const int world_index = world_->add_body(r.model, r.state, scenario_.assembly.representation);

  merged_specs_.push_back(merged_script(scenario_, *a.spec, a.model, r.model));
  merge_log_.push_back({a.id.value, b.id.value, next_body_id_.value});

  // The new body list: the merged body takes the lower of the two indices, the other goes; the
  // rotor bank is rebuilt in the new order and every rotor keeps its state.
  const int keep = std::min(receiving, arriving), drop = std::max(receiving, arriving);
  const std::size_t waypoint = a.waypoint;
  std::vector<BodyRuntime> bodies;
  RotorBank bank;
  const double control_dt = dt_s_ * static_cast<double>(control_every_);
  for (int i = 0; i < body_count(); ++i) {
    if (i == drop) continue;
    if (i == keep) {
      BodyRuntime m = make_body_runtime(scenario_, merged_specs_.back(), r.model, world_index, bank, control_dt);
      m.id = next_body_id_;
      ++next_body_id_.value;
      m.waypoint = waypoint;
      m.setpoint_set = false;
      m.phase = a.phase;  // the receiving body's: the arriving one flew in (a crashed one docks no more)
      m.idling = a.idling;
      m.rest_z_m = a.rest_z_m;
      bodies.push_back(std::move(m));
      continue;
    }
    BodyRuntime& o = bodies_[static_cast<std::size_t>(i)];
    o.rotor_begin = bank.add_body(o.model.rotors, o.model.mass_G.com_m, scenario_.module.rotor);
    o.rotor_end = bank.size();
    o.bounds_version = static_cast<std::uint64_t>(-1);
    bodies.push_back(std::move(o));
  }
  bank.take_state(rotors_);
  rotors_ = std::move(bank);
  bodies_ = std::move(bodies);
  states_.erase(states_.begin() + drop);
  // Bullet's own state of the new body, just after: what the momentum check reads.
  states_[static_cast<std::size_t>(keep)] = world_->state(world_index);
  const BodyState& after = states_[static_cast<std::size_t>(keep)];
  bodies_[static_cast<std::size_t>(keep)].approach_stale = true;  // the next sense takes `after` if it needs it
  guide_body(bodies_[static_cast<std::size_t>(keep)], time_s());

  // Watch the pairs again: indices above `drop` moved down by one; pairs of the two merged
  // bodies are gone, those of the merged body are new.
  // A third body that one of the two had captured stays captured by the merged body: the same
  // slot, the same latch clock, still not colliding.
  const auto renumber = [&](int i) { return i == receiving || i == arriving ? keep : (i > drop ? i - 1 : i); };
  std::vector<Docking> kept, inherited;
  for (Docking e : docking_) {
    const bool involved = e.body_a == receiving || e.body_a == arriving || e.body_b == receiving || e.body_b == arriving;
    if (involved && (e.body_a == d.body_a && e.body_b == d.body_b)) continue;  // the pair that latched
    e.body_a = renumber(e.body_a);
    e.body_b = renumber(e.body_b);
    if (e.body_a > e.body_b) std::swap(e.body_a, e.body_b);
    (involved ? inherited : kept).push_back(std::move(e));
  }
  docking_ = std::move(kept);
  find_docking_candidates();
  active_pairs_ = 0;
  for (Docking& e : docking_) {
    if (e.body_a != keep && e.body_b != keep) {
      if (e.active()) ++active_pairs_;
      continue;
    }
    for (const Docking& old : inherited)
      if (old.body_a == e.body_a && old.body_b == e.body_b && old.latch.state() != LatchState::Free) {
        e.latch = old.latch;
        e.colliding = old.colliding;
        world_->set_pair_collision(bodies_[e.body_a].world_index, bodies_[e.body_b].world_index, e.colliding);
        // A capture the merged body inherits: its pull for the new slot, made now, as at a capture.
        if (e.latch.state() == LatchState::Captured && scenario_.docking.pull == scenario::PullModel::Constraint) {
          const BodyRuntime& ea = bodies_[e.body_a];
          const BodyRuntime& eb = bodies_[e.body_b];
          e.pull = world_->add_pull(e.pair.arriving == 0 ? ea.world_index : eb.world_index,
                                   e.pair.arriving == 0 ? eb.world_index : ea.world_index,
                                   slot_pull_def(e.pair, ea.model, eb.model, scenario_.docking));
        }
      }
    if (e.active()) ++active_pairs_;
  }
  plan_parallel_work();
  ++merges_;
  merge_wall_s_.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());

  const double mass = r.model.mass_kg();
  events_.emplace_back(event::Merge{time_s(), ids_before, bodies_[static_cast<std::size_t>(keep)].id, r.model.level,
                                 r.closed_ports, r.model.modules, r.correction_m, r.correction_deg,
                                 r.linear_momentum_before_kgm_s, linear_momentum_kgm_s(mass, after),
                                 r.angular_momentum_before_kgm2_s,
                                 angular_momentum_kgm2_s(mass, r.model.mass_G.inertia_kgm2, after)});
}

namespace {
template <class V>
void visit_body_state(V& v, BodyState& s) {
  v(s.com_W);
  v(s.q_WB);
  v(s.velocity_W);
  v(s.omega_W);
}
}  // namespace

template <class V>
void visit_fields(V& v, Simulation::MergeRecord& m) {
  v(m.receiving);
  v(m.arriving);
  v(m.merged);
}

template <class V>
void Simulation::visit_state(V& v) {
  v(steps_);
  v(done_);
  v(status_);
  v(max_tilt_deg_);
  v(merges_);
  v(captures_failed_);
  v(bodies_crashed_);
  v(active_pairs_);
  v(next_body_id_.value);
  v.fixed(bodies_.size());
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    BodyRuntime& r = bodies_[b];
    v.fixed(r.id.value);
    v.fixed(r.rotor_begin);
    v.fixed(r.rotor_end);
    visit_body_state(v, states_[b]);  // Bullet's, as sensed after the last step
    v(r.phase);
    v(r.idling);
    v(r.rest_z_m);
    v(r.approach_stale);
    visit_body_state(v, r.approach);
    v(r.waypoint);
    v(r.setpoint_set);
    v(r.setpoint.guidance);
    v(r.setpoint.position_W);
    v(r.setpoint.velocity_W);
    v(r.setpoint.acceleration_W);
    v(r.setpoint.yaw_rad);
    v(r.setpoint.attitude_WB);
    v(r.wrench_cmd);
    v(r.saturated);
    if (r.pid) r.pid->visit_state(v);
    if (r.allocator) r.allocator->visit_state(v);
  }
  rotors_.visit_state(v);
  v.fixed(docking_.size());
  for (Docking& d : docking_) {
    v.fixed(static_cast<std::uint64_t>(d.body_a));
    v.fixed(static_cast<std::uint64_t>(d.body_b));
    d.latch.visit_state(v);
    v(d.colliding);
    v(d.retry_since_s);
    v(d.retry_from_W);
    v(d.retry_target_W);
  }
  // Bullet's: the bases as it holds them, the contact manifolds with their warm-start impulses,
  // the pulls' order and the collision switches (engine/world_state.h).
  if constexpr (V::kReads) {
    restored_world_.visit(v);
  } else {
    WorldState w = world_->save_state();
    w.visit(v);
  }
}

std::uint64_t Simulation::state_hash() const {
  StateHash h;
  const_cast<Simulation*>(this)->visit_state(h);  // the encoders only read
  return h.value();
}

// The structure first (what the model is made of: the merges, the bodies with their world
// indices, the latch pairs watched with their pulls), then the field list.
std::string Simulation::save_state(const ScenarioSections& sections) const {
  StateWriter w;
  w(merge_log_);
  w(bodies_.size());
  for (const BodyRuntime& b : bodies_) {
    w(b.id.value);
    w(b.world_index);
  }
  w(docking_.size());
  for (const Docking& d : docking_) {
    w(d.body_a);
    w(d.body_b);
    w(d.pull.value);
  }
  const_cast<Simulation*>(this)->visit_state(w);
  return frame_state(sections, w.bytes());
}

// What the stepping relies on, checked in a state read back (a file with a valid checksum may
// still have been written by something else than ftasim): a value out of range is refused, not
// flown.
void Simulation::check_restored() const {
  const auto fail = [](const char* what) { throw StateFileError(std::string("it does not hold a valid state: ") + what); };
  if (!rotors_.state_fits()) fail("its rotor arrays do not fit the model");
  if (steps_ < 0) fail("a negative step");
  if (static_cast<int>(status_) < 0 || static_cast<int>(status_) > static_cast<int>(RunStatus::LostControl)) fail("an unknown status");
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    const BodyRuntime& r = bodies_[b];
    const BodyState& s = states_[b];
    if (!(std::abs(s.q_WB.squaredNorm() - 1.0) < 1e-9) || !(std::abs(r.approach.q_WB.squaredNorm() - 1.0) < 1e-9))
      fail("a body's attitude that is not a unit quaternion");
    if (r.waypoint != BodyRuntime::kNoWaypoint && r.waypoint >= r.spec->waypoints.size()) fail("a waypoint index beyond the script");
    if (static_cast<int>(r.phase) < 0 || static_cast<int>(r.phase) > static_cast<int>(BodyPhase::Crashed)) fail("an unknown body phase");
    if (static_cast<int>(r.setpoint.guidance) < 0 || static_cast<int>(r.setpoint.guidance) > 1) fail("an unknown guidance");
    if (r.allocator && !r.allocator->state_fits()) fail("an allocator's warm start that does not fit its rotors");
  }
  for (const Docking& d : docking_)
    if (static_cast<int>(d.latch.state()) < 0 || static_cast<int>(d.latch.state()) > static_cast<int>(LatchState::Latched))
      fail("an unknown latch state");
  if (active_pairs_ != std::count_if(docking_.begin(), docking_.end(), [](const Docking& d) { return d.active(); }))
    fail("a count of active latch pairs that is not theirs");
}

Simulation::Simulation(const scenario::Scenario& scenario, std::string_view saved_state, const ScenarioSections& sections,
                       int threads)
    : Simulation(scenario, threads, Unstarted{}) {
  restore(unframe_state(saved_state, sections));
}

void Simulation::restore(std::string_view body) {
  StateReader r(body);
  // Every body's model and script from the initial bodies and the merges (ids are handed out in
  // order: the initial bodies 0.., then one per merge).
  std::vector<MergeRecord> log;
  r(log);
  std::vector<std::optional<BodyModel>> model_of;
  std::vector<const scenario::InitialBody*> spec_of;
  for (const auto& init : scenario_.initial) {
    model_of.push_back(compile_body(scenario_, init));
    spec_of.push_back(&init);
  }
  merged_specs_.clear();
  for (const MergeRecord& m : log) {
    const auto known = [&](std::uint64_t id) { return id < model_of.size() && model_of[id]; };
    if (!known(m.receiving) || !known(m.arriving) || m.receiving == m.arriving || m.merged != model_of.size())
      throw StateFileError("damaged: its merges name bodies that do not exist");
    MergeResult merged;
    try {
      merged = merge_bodies(scenario_, *model_of[m.receiving], BodyState{}, *model_of[m.arriving], BodyState{});
    } catch (const std::invalid_argument&) {
      throw StateFileError("it does not fit this scenario: a merge it records cannot happen here");
    }
    merged_specs_.push_back(merged_script(scenario_, *spec_of[m.receiving], *model_of[m.receiving], merged.model));
    model_of.push_back(std::move(merged.model));
    spec_of.push_back(&merged_specs_.back());
    model_of[m.receiving].reset();  // merged away: no body has it any more
    model_of[m.arriving].reset();
  }
  // The bodies flying now, in their order, each with its rotors in the bank in that order.
  const std::size_t n = r.word();
  if (n == 0 || n > model_of.size()) throw StateFileError("damaged: its body count does not fit");
  const double control_dt = dt_s_ * static_cast<double>(control_every_);
  std::vector<BodyRuntime> bodies;
  RotorBank bank;
  std::vector<int> world_indices;
  module_count_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t id = r.word();
    const std::int64_t world_index = static_cast<std::int64_t>(r.word());
    // Each body has one world index, handed out in order: the initial bodies, then one per merge.
    if (id >= model_of.size() || !model_of[id] || world_index < 0 || world_index >= static_cast<std::int64_t>(model_of.size()) ||
        std::find(world_indices.begin(), world_indices.end(), world_index) != world_indices.end())
      throw StateFileError("damaged: a body it lists does not exist");
    world_indices.push_back(static_cast<int>(world_index));
    bodies.push_back(make_body_runtime(scenario_, *spec_of[id], *model_of[id], static_cast<int>(world_index), bank, control_dt));
    bodies.back().id = BodyId{id};
    module_count_ += static_cast<int>(bodies.back().model.modules.size());
    model_of[id].reset();  // one body each
  }
  bodies_ = std::move(bodies);
  rotors_ = std::move(bank);
  states_.assign(n, BodyState{});
  // The latch pairs watched, each with its pair recomputed from the two models.
  const std::size_t pairs = r.word();
  if (pairs > n * n) throw StateFileError("damaged: its latch pair count does not fit");
  docking_.clear();
  for (std::size_t k = 0; k < pairs; ++k) {
    Docking d;
    d.body_a = static_cast<int>(static_cast<std::int64_t>(r.word()));
    d.body_b = static_cast<int>(static_cast<std::int64_t>(r.word()));
    d.pull = PullId{static_cast<std::int32_t>(static_cast<std::int64_t>(r.word()))};
    if (d.pull.value < kNoPull.value) throw StateFileError("damaged: a latch pair's pull id is negative");
    if (d.body_a < 0 || d.body_b <= d.body_a || d.body_b >= static_cast<int>(n))
      throw StateFileError("damaged: a latch pair names bodies that do not exist");
    const std::optional<DockingPair> pair =
        docking_pair(bodies_[static_cast<std::size_t>(d.body_a)].model, bodies_[static_cast<std::size_t>(d.body_b)].model,
                     scenario_.assembly.level);
    if (!pair) throw StateFileError("it does not fit this scenario: a latch pair it watches cannot dock here");
    d.pair = *pair;
    docking_.push_back(std::move(d));
  }
  visit_state(r);
  if (!r.at_end()) throw StateFileError("damaged: bytes beyond its state");
  check_restored();
  if (steps_ >= total_steps_)
    throw StateFileError(fmt::format("its time {:.9g} s is not before sim.duration_s {:.9g} s", time_s(), scenario_.sim.duration_s));
  if (done_) throw StateFileError("its run had ended");
  // The world's counts: a body index per body made; pull ids, of which a step makes at most one
  // per latch pair (a capture), below the pulls handed out.
  if (restored_world_.bodies_added != static_cast<int>(model_of.size()))
    throw StateFileError("it does not hold a valid state: the world's body count is not that of its bodies and merges");
  const std::int64_t most_pulls = (steps_ + 1) * static_cast<std::int64_t>(std::max<std::size_t>(1, docking_.size()) + log.size());
  if (restored_world_.pulls_added < 0 || restored_world_.pulls_added > most_pulls)
    throw StateFileError("it does not hold a valid state: more pulls than captures could have made");
  for (const Docking& d : docking_)
    if (d.pull.value >= restored_world_.pulls_added) throw StateFileError("damaged: a latch pair's pull id was never handed out");
  // Bullet's world, new: the bodies at their indices in about their poses, the live pulls in the
  // solver's order, then the state exactly (PhysicsWorld::restore_state).
  if (world_->bodies_added() > 0) world_ = std::make_unique<PhysicsWorld>(dt_s_);
  std::vector<std::size_t> by_index(n);
  for (std::size_t i = 0; i < n; ++i) by_index[i] = i;
  std::sort(by_index.begin(), by_index.end(), [&](std::size_t x, std::size_t y) {
    return bodies_[x].world_index < bodies_[y].world_index;
  });
  for (const std::size_t b : by_index)
    world_->add_body_at(bodies_[b].world_index, bodies_[b].model, states_[b], scenario_.assembly.representation);
  for (const int handle : restored_world_.pull_order) {
    const auto d = std::find_if(docking_.begin(), docking_.end(), [&](const Docking& e) { return e.pull == PullId{handle}; });
    if (d == docking_.end()) throw StateFileError("damaged: a pull holds no latch pair");
    const BodyRuntime& a = bodies_[static_cast<std::size_t>(d->body_a)];
    const BodyRuntime& b = bodies_[static_cast<std::size_t>(d->body_b)];
    world_->restore_pull(PullId{handle}, d->pair.arriving == 0 ? a.world_index : b.world_index,
                         d->pair.arriving == 0 ? b.world_index : a.world_index,
                         slot_pull_def(d->pair, a.model, b.model, scenario_.docking));
  }
  world_->restore_state(restored_world_);
  restored_world_ = WorldState{};
  plan_parallel_work();  // reads the world (which bodies are links)
  if (scenario_.docking.pull == scenario::PullModel::Constraint)
    for (const Docking& d : docking_)
      if (d.latch.state() == LatchState::Captured && !world_->has_pull(d.pull))
        throw StateFileError("it does not hold a valid state: a captured latch pair without its pull");
  for (std::size_t b = 0; b < n; ++b) {
    const BodyState s = world_->state(bodies_[b].world_index);
    if (s.com_W != states_[b].com_W || s.q_WB.coeffs() != states_[b].q_WB.coeffs() || s.velocity_W != states_[b].velocity_W ||
        s.omega_W != states_[b].omega_W)
      throw StateFileError("damaged: a body's state and its Bullet base disagree");
  }
  merge_log_ = std::move(log);
  events_.clear();  // the restored run's events are those after the state's time
  merge_wall_s_.clear();
  profile_ = StageProfile{};
}

bool Simulation::assembled() const {
  return bodies_.size() == 1 &&
         static_cast<std::int64_t>(bodies_[0].model.modules.size()) == assembly::modules_in_level(scenario_.assembly.level);
}

Simulation::SlotErrors Simulation::slot_errors() const {
  // The target assembly placed on the body that holds module 0.
  SlotErrors out;
  const int target = scenario_.assembly.level;
  int ref = 0;
  for (int bi = 0; bi < body_count(); ++bi)
    for (const assembly::ModuleId m : bodies_[bi].model.modules)
      if (m.value == 0) ref = bi;
  const BodyRuntime& r = bodies_[ref];
  const BodyState& rs = states_[ref];
  const double unit_m = assembly::module_geometry(scenario_.module).submodule_circumradius_m;
  const assembly::LatticePoint ref_centre = group_centre_lattice(r.model.level, r.model.first_module, target);
  const Eigen::Vector3d ref_G = body_position_W(ref);
  for (int bi = 0; bi < body_count(); ++bi) {
    const BodyRuntime& b = bodies_[bi];
    const BodyState& s = states_[bi];
    const double attitude_deg = rs.q_WB.angularDistance(s.q_WB) * 180.0 / std::numbers::pi;
    for (std::size_t i = 0; i < b.model.modules.size(); ++i) {
      const assembly::LatticePoint slot = assembly::module_centre_lattice(b.model.modules[i], target);
      const Eigen::Vector3d slot_W = ref_G + rs.q_WB * (slot.position(unit_m) - ref_centre.position(unit_m));
      const Eigen::Vector3d at_W = s.com_W + s.q_WB * b.model.module_centres_B[i];
      const double error_m = (at_W - slot_W).norm();
      out.max_error_m = std::max(out.max_error_m, error_m);
      out.max_attitude_error_deg = std::max(out.max_attitude_error_deg, attitude_deg);
      if (error_m <= 0.01 && attitude_deg <= 1.0) ++out.modules_in_slot;
    }
  }
  return out;
}

}  // namespace ftasim::engine
