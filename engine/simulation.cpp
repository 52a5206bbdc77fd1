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
#include "engine/random_stream.h"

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
    : scenario_(scenario), world_(std::make_unique<PhysicsWorld>(1.0 / scenario.sim.physics_rate_hz, field_of(scenario))), executor_(threads) {
  model_.dt_s = 1.0 / scenario.sim.physics_rate_hz;
  model_.control_every = std::llround(scenario.sim.physics_rate_hz / scenario.sim.control_rate_hz);
  model_.record_every = std::llround(scenario.sim.physics_rate_hz / scenario.sim.record_rate_hz);
  model_.total_steps = std::llround(scenario.sim.duration_s * scenario.sim.physics_rate_hz);
  wind_W_ = Eigen::Vector3d(scenario.wind.velocity_m_s[0], scenario.wind.velocity_m_s[1], scenario.wind.velocity_m_s[2]);
  struck_.reserve(8);  // grows only in a step in which more bodies than that strike obstacles
  contacts_.reserve(64);
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) fault_order_.push_back(i);
  std::stable_sort(fault_order_.begin(), fault_order_.end(), [&](std::size_t a, std::size_t b) {
    return scenario.faults[a].armed_s() < scenario.faults[b].armed_s();
  });
}

void Simulation::start() {
  const double control_dt = model_.dt_s * static_cast<double>(model_.control_every);
  for (const auto& init : scenario_.initial) {
    BodyModel model = compile_body(scenario_, init);
    const BodyState start = initial_state(model, init);
    FTASIM_DEMAND(start.com_W.allFinite() && start.velocity_W.allFinite() && start.omega_W.allFinite() &&
                      std::abs(start.q_WB.squaredNorm() - 1.0) < 1e-12,
                  "a body starts in a finite state with a unit quaternion (the loader's ranges)");
    const int world_index = world_->add_body(model, start, scenario_.assembly.representation);
    BodyDesign& design =
        model_.bodies.emplace_back(make_body_design(scenario_, init, std::move(model), world_index, model_.rotors, control_dt));
    design.id = state_.next_body_id;
    ++state_.next_body_id.value;
    BodyFlight& flight = state_.bodies.emplace_back();
    if (init.on_ground) {
      flight.phase = BodyPhase::Resting;
      flight.rest_z_m = init.position_m[2];
    }
    model_.module_count += static_cast<int>(design.model.modules.size());
  }
  state_.motion.resize(model_.bodies.size());
  state_.rotors = model_.rotors.initial_state();
  find_docking_candidates();
  plan_parallel_work();
  if (assembled()) state_.assembled_s = 0.0;  // it starts complete
  events_.emplace_back(
      event::Start{0.0, model_.bodies.size(), static_cast<std::size_t>(model_.module_count), model_.rotors.size()});
  // Start with the rotors at the speeds that hold the body's weight, as a flight starts from
  // hover: the first control step then only corrects, it does not spin up from rest.
  sense();
  guide();
  control();
  state_.rotors.hold_commands();
}

int Simulation::index_of(BodyId id) const {
  const auto it = std::find_if(model_.bodies.begin(), model_.bodies.end(), [&](const BodyDesign& b) { return b.id == id; });
  FTASIM_DEMAND(it != model_.bodies.end(), "a BodyId names a body flying now (ids are never reused: one kept across a merge names none)");
  return static_cast<int>(it - model_.bodies.begin());
}

const Simulation::StepStart* Simulation::step_start(int b) const {
  if (before_step_ != state_.steps) return nullptr;
  const BodyId id = model_.bodies[static_cast<std::size_t>(b)].id;
  // The body's index then: its index now unless a merge after sense shifted it.
  const auto i = static_cast<std::size_t>(b);
  if (i < before_id_.size() && before_id_[i] == id) return &step_start_[i];
  for (std::size_t k = 0; k < before_id_.size(); ++k)
    if (before_id_[k] == id) return &step_start_[k];
  return nullptr;
}

Eigen::Vector3d Simulation::body_position_W(int b) const {
  return engine::body_position_W(model_.bodies[static_cast<std::size_t>(b)], state_.motion[static_cast<std::size_t>(b)]);
}

void Simulation::step() {
  if (state_.done) return;
  if (faults_armed_ < fault_order_.size() || !state_.faults.empty()) inject_faults();
  // state_.motion holds the state at the start of this step: read at the end of the last one.
  if (state_.steps % model_.control_every == 0) {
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
  if (state_.done || model_.pairs.empty()) return;
  StageTimer t(profile_, Stage::Dock);
  dock();
}

namespace {
// PendingFault's stored codes (RotorFault, FaultDetection) as the outputs' words.
const char* fault_mode_name(std::uint8_t mode) { return scenario::fault_mode_word(static_cast<scenario::FaultMode>(mode - 1)); }
const char* fault_detection_name(std::uint8_t d) { return scenario::fault_detection_word(static_cast<scenario::FaultDetection>(d)); }
}  // namespace

void Simulation::arm_fault(const scenario::FaultSpec& f) {
  // Its draws, in this order: the time (a window's), then the rotors (random ones).
  RandomStream rng(scenario_.sim.seed, RandomPurpose::Faults, state_.fault_draws);
  PendingFault p;
  p.t_s = f.random_time ? rng.uniform(f.from_s, f.to_s) : f.t_s;
  const int total = 4 * model_.module_count;  // the target's rotors, then the spares'
  switch (f.pick) {
    case scenario::FaultPick::Rotors: p.rotors.assign(f.rotors.begin(), f.rotors.end()); break;
    case scenario::FaultPick::ModuleRotor: p.rotors = {4 * f.module + f.k}; break;
    case scenario::FaultPick::Module: p.rotors = {4 * f.module, 4 * f.module + 1, 4 * f.module + 2, 4 * f.module + 3}; break;
    case scenario::FaultPick::Random: {
      // The first `random` of a uniform shuffle (Fisher-Yates, one draw per rotor picked).
      std::vector<std::int32_t> ids(static_cast<std::size_t>(total));
      for (int i = 0; i < total; ++i) ids[static_cast<std::size_t>(i)] = i;
      for (int i = 0; i < f.random; ++i) {
        const auto j = static_cast<std::size_t>(i) + static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(total - i)));
        std::swap(ids[static_cast<std::size_t>(i)], ids[j]);
      }
      p.rotors.assign(ids.begin(), ids.begin() + f.random);
      break;
    }
  }
  std::sort(p.rotors.begin(), p.rotors.end());
  FTASIM_DEMAND(!p.rotors.empty() && p.rotors.front() >= 0 && p.rotors.back() < total &&
                    std::adjacent_find(p.rotors.begin(), p.rotors.end()) == p.rotors.end(),
                "a fault names distinct rotors of the assembly (the loader's rule)");
  p.mode = static_cast<std::uint8_t>(static_cast<int>(f.mode) + 1);
  if (f.speed_rad_s) p.speed_rad_s = *f.speed_rad_s;
  p.factor = f.factor;
  p.detection = static_cast<std::uint8_t>(f.detection);
  if (f.detection == scenario::FaultDetection::Immediate) p.detect_s = p.t_s;
  if (f.detection == scenario::FaultDetection::Delayed) p.detect_s = p.t_s + f.delay_s;
  state_.fault_draws = rng.draws();
  state_.faults.push_back(std::move(p));
}

void Simulation::inject_faults() {
  const double t = time_s();
  while (faults_armed_ < fault_order_.size() && scenario_.faults[fault_order_[faults_armed_]].armed_s() <= t)
    arm_fault(scenario_.faults[fault_order_[faults_armed_++]]);
  const RotorBank& bank = model_.rotors;
  const auto ids = bank.rotor_id();
  const auto index_of_rotor = [&](std::int32_t id) {
    return static_cast<std::size_t>(std::find(ids.begin(), ids.end(), id) - ids.begin());
  };
  // One event per module hit, its rotors ascending.
  const auto per_module = [&](const PendingFault& p, auto&& emit) {
    for (std::size_t a = 0; a < p.rotors.size();) {
      std::size_t b = a;
      std::vector<int> rotors;
      while (b < p.rotors.size() && p.rotors[b] / 4 == p.rotors[a] / 4) rotors.push_back(p.rotors[b++]);
      emit(p.rotors[a] / 4, std::move(rotors));
      a = b;
    }
  };
  for (PendingFault& p : state_.faults) {
    if (!p.struck && p.t_s <= t) {
      p.struck = true;
      for (const std::int32_t id : p.rotors)
        bank.apply_fault(state_.rotors, index_of_rotor(id), static_cast<RotorFault>(p.mode), p.speed_rad_s, p.factor);
      per_module(p, [&](int module, std::vector<int> rotors) {
        events_.emplace_back(event::Fault{t, module, std::move(rotors), fault_mode_name(p.mode), fault_detection_name(p.detection)});
      });
    }
    if (p.struck && !p.detected && p.detect_s <= t) {
      p.detected = true;
      for (const std::int32_t id : p.rotors) bank.detect_fault(state_.rotors, index_of_rotor(id));
      per_module(p, [&](int module, std::vector<int> rotors) {
        events_.emplace_back(event::FaultDetected{t, module, std::move(rotors), fault_mode_name(p.mode)});
      });
    }
  }
  // Done with: struck and detected. Undetected ones stay (never: for good).
  std::erase_if(state_.faults, [](const PendingFault& p) { return p.struck && p.detected; });
}

void Simulation::plan_parallel_work() {
  const std::size_t n = model_.bodies.size();
  // Every body's control scratch, sized for its rotors (after a merge or a restore their rotors
  // moved in the bank, and the cached bounds are rebuilt).
  work_.clear();
  for (const BodyDesign& b : model_.bodies) work_.push_back(make_body_work(b));
  rotor_blocks_.clear();
  first_block_.assign(n, 0);
  links_.assign(n, 0);
  energy_slot_.assign(n + 1, 0);
  for (std::size_t b = 0; b < n; ++b) {
    const BodyDesign& body = model_.bodies[b];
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
  near_slot_.assign(model_.pairs.size(), 0);
  // Capacity only: after a merge the copies sense made before it still serve this step's record.
  step_start_.reserve(n);
  before_id_.reserve(n);
  model_.rotors.prepare(model_.dt_s);  // the lag factors, once: advance_sums then runs on many threads at once
}

void Simulation::note_collisions() {
  const std::vector<std::uint64_t>& now = world_->touching_pairs();
  const auto body_at = [&](int world_index) {
    for (std::size_t b = 0; b < model_.bodies.size(); ++b)
      if (model_.bodies[b].world_index == world_index) return static_cast<int>(b);
    return -1;
  };
  // Bodies may start touching (the loader allows it): what touches after the first step was
  // placed so, not a collision.
  const bool first_step = state_.steps == 1;
  for (const std::uint64_t key : now) {
    if (first_step || std::binary_search(state_.touching.begin(), state_.touching.end(), key)) continue;  // touching since before
    const int a = body_at(static_cast<int>(key >> 32)), b = body_at(static_cast<int>(key & 0xffffffffu));
    if (a < 0 || b < 0) continue;
    // Two bodies that are to dock here meet in their slot: the latch's business, not a collision.
    const bool docking = std::any_of(model_.pairs.begin(), model_.pairs.end(), [&](const LatchPairDesign& d) {
      return d.body_a == std::min(a, b) && d.body_b == std::max(a, b);
    });
    if (docking) continue;
    ++state_.collisions;
    // Their centres' relative speed as the step began (state_.motion is still that state).
    const double speed = (state_.motion[static_cast<std::size_t>(a)].velocity_W - state_.motion[static_cast<std::size_t>(b)].velocity_W).norm();
    events_.emplace_back(event::Collision{time_s(), body_id(std::min(a, b)), body_id(std::max(a, b)), -1, speed});
  }
  // A contact lasts while Bullet keeps a point between the two (within its breaking threshold):
  // bodies that brush apart by a millimetre and back stay in one contact.
  contacts_.clear();
  for (const std::uint64_t key : world_->near_pairs())
    if (std::binary_search(now.begin(), now.end(), key) || std::binary_search(state_.touching.begin(), state_.touching.end(), key))
      contacts_.push_back(key);
  state_.touching.assign(contacts_.begin(), contacts_.end());  // within its capacity but where contacts grow
}

void Simulation::sense() {
  if (!world_->touching_pairs().empty() || !state_.touching.empty()) note_collisions();  // near ones are in touching
  // A flying body that meets an obstacle strikes it with its rotors: a collision, and a crash
  // (monitor), with the touching point's speed as the step began.
  if (!scenario_.obstacles.empty())
    for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
      const ObstacleContact o = world_->obstacle_contact(model_.bodies[b].world_index);
      if (state_.bodies[b].phase != BodyPhase::Flying || !(o.pushed || o.distance_m <= 0.0)) continue;
      const BodyState& before = state_.motion[b];
      const double speed = (before.velocity_W + before.omega_W.cross(o.point_W - before.com_W)).norm();
      ++state_.collisions;
      events_.emplace_back(event::Collision{time_s(), model_.bodies[b].id, kNoBody, o.obstacle, speed});
      struck_.push_back({static_cast<int>(b), speed, tilt_deg(before.q_WB)});
    }
  // outputs.latch_loads: each body as it began the step, for loads recorded after it (after
  // every step: a run may end, and record, on any), with whether a capture pulled it (the pairs
  // are still as the step began: dock comes after).
  const bool keep_before = scenario_.outputs.latch_loads && state_.steps > 0;  // not the start's reading
  if (keep_before) {
    before_step_ = state_.steps;
    step_start_.resize(model_.bodies.size());  // within the capacity reserved
    before_id_.resize(model_.bodies.size());
    for (StepStart& x : step_start_) x.pulled = false;
    for (std::size_t k = 0; k < model_.pairs.size(); ++k)
      if (state_.pairs[k].latch.state() == LatchState::Captured) {
        step_start_[static_cast<std::size_t>(model_.pairs[k].body_a)].pulled = true;
        step_start_[static_cast<std::size_t>(model_.pairs[k].body_b)].pulled = true;
      }
  }
  // On this thread, not in parallel: Bullet's step just wrote these bodies on this thread, and
  // reading them from another core moves their cache lines there and back again for the next
  // Bullet step (measured with 1024 free bodies: sense 28 -> 93 us, Bullet's step 419 -> 545 us).
  for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
    const int world_index = model_.bodies[b].world_index;
    BodyFlight& body = state_.bodies[b];
    if (body.approach_stale) {
      const GroundContact& g = world_->ground_contact(world_index);
      if (g.pushed || g.near()) {
        body.approach = state_.motion[b];  // the state before this step: the last one without a push
        body.approach_stale = false;
      }
    }
    if (keep_before) {
      step_start_[b].motion = state_.motion[b];
      before_id_[b] = model_.bodies[b].id;
    }
    state_.motion[b] = world_->state(world_index);
    // A finite attitude that is not a unit quaternion is ftasim's bug (Bullet renormalises every
    // step); a NaN fails the comparison and passes, as a non-finite state is the flight's own
    // outcome (monitor: diverged).
    const Eigen::Quaterniond& q = state_.motion[b].q_WB;
    FTASIM_DEMAND(!(std::abs(q.squaredNorm() - 1.0) >= 1e-9), "every body's attitude is a unit quaternion");
  }
}

void Simulation::guide() {
  const double t = time_s();
  profile_.note_threads(Stage::Guide, executor_.for_each(model_.bodies.size(), kLightGrain, [&](std::size_t bi) {
    took_over_[bi] = guide_body(model_.bodies[bi], state_.bodies[bi], t) ? 1 : 0;
  }));
  for (std::size_t bi = 0; bi < model_.bodies.size(); ++bi)
    if (took_over_[bi])  // one event as each waypoint takes over, the first one included
      events_.emplace_back(event::Waypoint{t, model_.bodies[bi].id, state_.bodies[bi].waypoint});
  // A landing waypoint: from its t_s the reference descends straight down at half the landing
  // speed (a touchdown well inside the landing envelope), until the body rests and idles.
  const double descent_m_s = 0.5 * scenario_.sim.landing_speed_m_s;
  for (std::size_t bi = 0; bi < model_.bodies.size(); ++bi) {
    BodyFlight& b = state_.bodies[bi];
    if (b.waypoint == BodyFlight::kNoWaypoint) continue;
    const scenario::Waypoint& w = model_.bodies[bi].spec->waypoints[b.waypoint];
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
  if (state_.active_pairs == 0) return;  // no body backing off or retrying: nothing to override
  for (std::size_t k = 0; k < model_.pairs.size(); ++k) {
    const LatchPairDesign& pd = model_.pairs[k];
    LatchPairState& d = state_.pairs[k];
    const int arriving = pd.arriving();
    const int receiving = pd.receiving();
    BodyFlight& b = state_.bodies[static_cast<std::size_t>(arriving)];
    if (d.latch.backing_off()) {
      const BodyState& r = state_.motion[static_cast<std::size_t>(receiving)];
      b.setpoint.position_W = body_position_W(receiving) +
                              r.q_WB * (pd.pair.slot_offset_m + (spec.standoff_m + spec.capture_gap_m) * pd.pair.axis);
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
      --state_.active_pairs;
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
  RotorState& rotors = state_.rotors;
  if (!table.empty()) {
    // Open loop: the row in force at this time, held until the next row.
    const double t = time_s();
    const auto row_it = std::upper_bound(table.t_s.begin(), table.t_s.end(), t + 1e-12);
    if (row_it == table.t_s.begin()) return;  // before the first row: keep the start speeds
    const std::size_t row = static_cast<std::size_t>(row_it - table.t_s.begin()) - 1;
    const auto ids = model_.rotors.rotor_id();
    for (std::size_t i = 0; i < rotors.size(); ++i)
      rotors.set_command(i, table.speed_rad_s[row * table.rotors + static_cast<std::size_t>(ids[i])]);
    return;
  }
  // Each body's controller and allocation write its own flight state, its own scratch and its
  // own rotors' commands.
  profile_.note_threads(Stage::Control, executor_.for_each(model_.bodies.size(), 1, [&](std::size_t bi) {
    const BodyDesign& d = model_.bodies[bi];
    BodyFlight& f = state_.bodies[bi];
    if (f.phase == BodyPhase::Crashed) return;  // its rotors are stopped
    if (idles(d, f)) {
      if (!f.idling) {  // the integrators would wind up against the ground
        f.pid = PidState{};
        f.idling = true;
        f.wrench_cmd.setZero();
        f.saturated = false;
      }
      for (std::size_t i = d.rotor_begin; i < d.rotor_end; ++i) rotors.set_command(i, rotors.lower_rad_s[i]);
      return;
    }
    f.idling = false;
    control_body(d, f, work_[bi], state_.motion[bi], model_.rotors, rotors);
  }));
}

bool Simulation::idles(const BodyDesign& d, const BodyFlight& f) const {
  if (f.phase != BodyPhase::Resting) return false;
  // On a landing waypoint, or with the reference not (yet) above where it rests: a take-off
  // starts once the reference rises 1 cm above that.
  if (f.waypoint != BodyFlight::kNoWaypoint && d.spec->waypoints[f.waypoint].land) return true;
  return f.setpoint.position_W.z() <= f.rest_z_m + 0.01;
}

int Simulation::bodies_landed() const {
  return static_cast<int>(std::count_if(state_.bodies.begin(), state_.bodies.end(),
                                        [](const BodyFlight& b) { return b.phase == BodyPhase::Resting; }));
}

void Simulation::apply_loads() {
  const RotorBank& bank = model_.rotors;
  RotorState& rotors = state_.rotors;
  const double dt_s = model_.dt_s;
  // The rotor blocks of large bodies first, each on its own (RotorBlock).
  if (!rotor_blocks_.empty())
    profile_.note_threads(Stage::Rotors, executor_.for_each(rotor_blocks_.size(), 1, [&](std::size_t k) {
      const RotorBlock& r = rotor_blocks_[k];
      block_sums_[k] = bank.advance_sums(rotors, r.begin, r.end, dt_s);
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
    rotors.add_shaft_energy(energy_J);
    const int w = model_.bodies[bi].world_index;
    if (links_[bi])
      world_->apply_to_module(w, static_cast<int>(m), force_W, torque_W);
    else
      world_->apply(w, force_W, torque_W);
  };
  profile_.note_threads(Stage::Rotors, executor_.for_each(model_.bodies.size(), 16, [&](std::size_t bi) {
    const BodyDesign& b = model_.bodies[bi];
    const BodyState& s = state_.motion[bi];
    if (!links_[bi]) {
      // All rotors of the body summed into one wrench: one Bullet call per body, not per rotor.
      const Eigen::Matrix3d R_BW = s.q_WB.conjugate().toRotationMatrix();
      const Eigen::Vector3d omega_B = R_BW * s.omega_W;
      const Eigen::Vector3d velocity_B = R_BW * (s.velocity_W - wind_W_);  // through the air
      RotorSums sums;
      if (b.rotor_count() <= kRotorBlock) {
        sums = bank.advance_sums(rotors, b.rotor_begin, b.rotor_end, dt_s);
      } else {
        const std::size_t first = first_block_[bi];
        sums = block_sums_[first];
        for (std::size_t k = first + 1; k < rotor_blocks_.size() && rotor_blocks_[k].body == bi; ++k) sums.add(block_sums_[k]);
      }
      const Wrench rotor = sums.total(omega_B);
      const Wrench air = body_drag(b.model.module_centres_B, scenario_.module.drag, velocity_B, omega_B);
      put(bi, 0, sums.energy_J(dt_s), s.q_WB * (rotor.force_B + air.force_B), s.q_WB * (rotor.torque_B + air.torque_B));
      return;
    }
    // Links: each module's own rotors and drag act on its own link, so that joint loads are real.
    const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
    const Eigen::Vector3d omega_B = R_WB.transpose() * s.omega_W;
    const Eigen::Vector3d velocity_B = R_WB.transpose() * (s.velocity_W - wind_W_);
    for (std::size_t m = 0; m < b.model.modules.size(); ++m) {
      const std::size_t first = b.rotor_begin + 4 * m;
      const RotorSums sums = bank.advance_sums(rotors, first, first + 4, dt_s);
      const Wrench rotor = sums.total(omega_B);
      const Wrench drag = body_drag(std::span(&b.model.module_centres_B[m], 1), scenario_.module.drag, velocity_B, omega_B);
      const Eigen::Vector3d force = rotor.force_B + drag.force_B;
      // advance and body_drag give moments about the body's com; the link wants its own com.
      const Eigen::Vector3d torque = rotor.torque_B + drag.torque_B - b.model.module_mass_B[m].com_m.cross(force);
      put(bi, m, sums.energy_J(dt_s), R_WB * force, R_WB * torque);
    }
  }));
  if (!direct) {
    // Into Bullet on this thread (see sense): one call per body, or per module of a links body.
    for (std::size_t bi = 0; bi < model_.bodies.size(); ++bi) {
      const std::size_t slot = energy_slot_[bi];
      const int w = model_.bodies[bi].world_index;
      if (!links_[bi]) {
        world_->apply(w, load_force_W_[slot], load_torque_W_[slot]);
        continue;
      }
      for (std::size_t m = 0; m < model_.bodies[bi].model.modules.size(); ++m)
        world_->apply_to_module(w, static_cast<int>(m), load_force_W_[slot + m], load_torque_W_[slot + m]);
    }
    // The shaft energy in body order (and module order within a links body), as one loop would add it.
    for (const double e : energy_J_) rotors.add_shaft_energy(e);
  }
  // The soft pull of every capture, equal and opposite on the pair (docking.h).
  if (state_.active_pairs == 0) return;
  if (scenario_.docking.pull == scenario::PullModel::Constraint) {
    // A Bullet constraint for each capture, from the step after the capture to the step after
    // its release, as the wrench below. It is made with the capture event (dock(); after a
    // merge, for a capture the merged body inherited, with the new slot) and removed here.
    for (LatchPairState& d : state_.pairs) {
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
  for (std::size_t k = 0; k < model_.pairs.size(); ++k) {
    if (state_.pairs[k].latch.state() != LatchState::Captured) continue;
    const LatchPairDesign& d = model_.pairs[k];
    const auto a = static_cast<std::size_t>(d.body_a), b = static_cast<std::size_t>(d.body_b);
    const CouplingWrench w = coupling_wrench(d.pair, model_.bodies[a].model, state_.motion[a], model_.bodies[b].model,
                                             state_.motion[b], scenario_.docking);
    world_->apply(model_.bodies[a].world_index, w.force_W[0], w.torque_W[0]);
    world_->apply(model_.bodies[b].world_index, w.force_W[1], w.torque_W[1]);
  }
}

void Simulation::integrate() {
  // Bullet's step: one world below kShardMinBodies (run inline), else each shard's on the executor.
  profile_.note_threads(Stage::Integrate, world_->step([this](std::size_t n, const auto& f) { return executor_.for_each(n, 1, f); }));
  ++state_.steps;
  if (state_.steps >= model_.total_steps)
    stop(state_.bodies_crashed > 0 ? RunStatus::Crashed : RunStatus::Ok, -1, "the planned duration was reached");
}

void Simulation::stop(RunStatus status, int body, std::string why) {
  if (state_.done) return;
  state_.status = status;
  state_.done = true;
  // The last event of every run: why it ended (no body when none caused it).
  events_.emplace_back(event::End{time_s(), status, body < 0 ? kNoBody : body_id(body), std::move(why)});
}

void Simulation::monitor() {
  const auto& sim = scenario_.sim;
  for (const Struck& k : struck_)
    if (!state_.done) crash(k.body, k.speed_m_s, k.tilt_deg, "obstacle contact");
  struck_.clear();
  profile_.note_threads(Stage::Monitor, executor_.for_each(model_.bodies.size(), kLightGrain, [&](std::size_t bi) {
    tilt_deg_[bi] = tilt_deg(state_.motion[bi].q_WB);
  }));
  for (std::size_t bi = 0; bi < model_.bodies.size() && !state_.done; ++bi) {
    const BodyState& s = state_.motion[bi];
    const int b = static_cast<int>(bi);
    BodyFlight& body = state_.bodies[bi];
    if (!s.com_W.allFinite() || !s.velocity_W.allFinite() || s.com_W.norm() > 1e4) {
      stop(RunStatus::Diverged, b, "the state left the finite range");
      return;
    }
    if (body.phase == BodyPhase::Crashed) continue;
    // Every collider of the body counts (a links body touches with any module).
    const GroundContact ground = world_->ground_contact(model_.bodies[bi].world_index);
    // A flying body meets the ground when the solver first pushes it (Bullet brakes a body that
    // would pass the ground within the step) or it is there; resting ends only once it is clear.
    if (body.phase == BodyPhase::Flying && (ground.pushed || ground.distance_m <= 0.0)) {
      // The touching point's downward speed before the ground pushed (BodyFlight::approach).
      const BodyState& a = body.approach;
      const double speed = std::max(0.0, -(a.velocity_W + a.omega_W.cross(ground.point_W - s.com_W)).z());
      const double tilt = tilt_deg(a.q_WB);
      if (speed <= sim.landing_speed_m_s && tilt <= sim.landing_tilt_deg) {
        body.phase = BodyPhase::Resting;
        body.rest_z_m = body_position_W(b).z();
        events_.emplace_back(event::Landed{time_s(), body_id(b), speed, tilt});
      } else {
        crash(b, speed, tilt, "ground contact");
        continue;
      }
    } else if (body.phase == BodyPhase::Resting && !ground.touching && !ground.pushed) {
      body.phase = BodyPhase::Flying;
      events_.emplace_back(event::TookOff{time_s(), body_id(b)});
    }
    if (!ground.pushed) {
      if (ground.near()) body.approach = s;
      body.approach_stale = !ground.near();
    }
    const double tilt = tilt_deg_[bi];
    state_.max_tilt_deg = std::max(state_.max_tilt_deg, tilt);
    // A body that loses yaw authority (a rotor fault) spins up level: the tilt never shows it.
    const double yaw_rate = std::abs((s.q_WB.conjugate() * s.omega_W).z()) * (180.0 / std::numbers::pi);
    state_.max_yaw_rate_deg_s = std::max(state_.max_yaw_rate_deg_s, yaw_rate);
    if (tilt > 90.0) {
      stop(RunStatus::LostControl, b, fmt::format("tilt {:.0f} deg", tilt));
      return;
    }
  }
}

namespace {
// A latch pair's design and state together, while the list of pairs is rebuilt (crash, merge).
struct WatchedPair {
  LatchPairDesign design;
  LatchPairState state;
};
std::vector<WatchedPair> watched_pairs(const Model& m, const State& s) {
  std::vector<WatchedPair> out;
  for (std::size_t k = 0; k < m.pairs.size(); ++k) out.push_back({m.pairs[k], s.pairs[k]});
  return out;
}
void set_watched_pairs(std::vector<WatchedPair> pairs, Model& m, State& s) {
  m.pairs.clear();
  s.pairs.clear();
  for (WatchedPair& p : pairs) {
    m.pairs.push_back(std::move(p.design));
    s.pairs.push_back(std::move(p.state));
  }
}
int count_active(const State& s) {
  return static_cast<int>(std::count_if(s.pairs.begin(), s.pairs.end(), [](const LatchPairState& d) { return d.active(); }));
}
}  // namespace

void Simulation::crash(int b, double speed_m_s, double tilt_deg, const char* what) {
  const BodyDesign& design = model_.bodies[static_cast<std::size_t>(b)];
  BodyFlight& body = state_.bodies[static_cast<std::size_t>(b)];
  body.phase = BodyPhase::Crashed;
  ++state_.bodies_crashed;
  for (std::size_t i = design.rotor_begin; i < design.rotor_end; ++i) state_.rotors.stop(i);
  body.wrench_cmd.setZero();
  body.saturated = false;
  events_.emplace_back(event::Crashed{time_s(), design.id, speed_m_s, tilt_deg});
  // Its docking pairs go: a crashed body docks no more (a capture's pull, its collisions off).
  std::vector<WatchedPair> kept;
  for (WatchedPair& p : watched_pairs(model_, state_)) {
    const LatchPairDesign& d = p.design;
    if (d.body_a != b && d.body_b != b) {
      kept.push_back(std::move(p));
      continue;
    }
    if (world_->has_pull(p.state.pull)) world_->remove_pull(p.state.pull);
    if (!p.state.colliding)
      world_->set_pair_collision(model_.bodies[static_cast<std::size_t>(d.body_a)].world_index,
                                 model_.bodies[static_cast<std::size_t>(d.body_b)].world_index, true);
  }
  set_watched_pairs(std::move(kept), model_, state_);
  near_slot_.assign(model_.pairs.size(), 0);
  state_.active_pairs = count_active(state_);
  const bool any_flying = std::any_of(state_.bodies.begin(), state_.bodies.end(),
                                      [](const BodyFlight& o) { return o.phase != BodyPhase::Crashed; });
  if (scenario_.sim.stop_on_crash || !any_flying)
    stop(RunStatus::Crashed, b, fmt::format("{} at {:.2f} m/s", what, speed_m_s));
}

double Simulation::position_error_m() const {
  double worst = 0.0;
  for (int b = 0; b < body_count(); ++b) {
    const BodyFlight& f = flight(b);
    if (f.phase == BodyPhase::Crashed) continue;  // it lies where it fell, whatever its reference
    const Eigen::Vector3d error = body_position_W(b) - f.setpoint.position_W;
    // Attitude guidance holds the altitude only: x and y drift by design.
    const bool altitude_only = f.setpoint.guidance == scenario::Guidance::Attitude;
    worst = std::max(worst, altitude_only ? std::abs(error.z()) : error.norm());
  }
  return worst;
}

void Simulation::module_poses(std::span<double> pose7, std::span<std::uint16_t> body_of_module) const {
  for (std::size_t bi = 0; bi < model_.bodies.size(); ++bi) {
    const BodyDesign& b = model_.bodies[bi];
    const BodyState& s = state_.motion[bi];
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
  const std::vector<WatchedPair> previous = watched_pairs(model_, state_);
  const int target = scenario_.assembly.level;
  std::vector<int> body_of_module(static_cast<std::size_t>(assembly::modules_in_level(target)), -1);
  for (std::size_t bi = 0; bi < model_.bodies.size(); ++bi)
    if (state_.bodies[bi].phase != BodyPhase::Crashed)
      for (const assembly::ModuleId m : model_.bodies[bi].model.modules)
        if (m.value < static_cast<std::int32_t>(body_of_module.size()))  // a spare (beyond the target) docks nowhere
          body_of_module[static_cast<std::size_t>(m.value)] = static_cast<int>(bi);
  std::set<std::pair<int, int>> pairs;
  for (const assembly::Port& port : assembly::assembly_ports(target)) {
    const int a = body_of_module[static_cast<std::size_t>(port.module_a.value)];
    const int b = body_of_module[static_cast<std::size_t>(port.module_b.value)];
    if (a >= 0 && b >= 0 && a != b) pairs.insert({std::min(a, b), std::max(a, b)});
  }
  std::vector<WatchedPair> watched;
  for (const auto& [a, b] : pairs) {
    const std::optional<DockingPair> pair =
        docking_pair(model_.bodies[static_cast<std::size_t>(a)].model, model_.bodies[static_cast<std::size_t>(b)].model, target);
    if (!pair) continue;
    WatchedPair d;
    d.design.body_a = a;
    d.design.body_b = b;
    d.design.pair = *pair;
    for (const WatchedPair& old : previous)
      if (old.design.body_a == a && old.design.body_b == b) {
        d.state.latch = old.state.latch;
        d.state.colliding = old.state.colliding;
        d.state.pull = old.state.pull;
      }
    watched.push_back(std::move(d));
  }
  set_watched_pairs(std::move(watched), model_, state_);
}

std::array<BodyId, 2> Simulation::pair_ids(int receiving, int arriving) const {
  return {body_id(receiving), body_id(arriving)};
}

void Simulation::dock() {
  const double t = time_s();
  const auto& spec = scenario_.docking;
  // A free pair farther from its slot than the capture envelope reaches cannot capture: skip
  // the full measure (many free bodies watch many pairs). Free pairs are looked at on control
  // steps only (at 0.15 m/s a body moves 0.3 mm in a 500 Hz period); captures every step.
  const double reach_m = std::hypot(spec.capture_gap_m, spec.capture_lateral_m);
  const bool control_step = state_.steps % model_.control_every == 0;
  if (!control_step && state_.active_pairs == 0) return;
  if (control_step)  // the reach test of every free pair, each its own slot
    profile_.note_threads(Stage::Dock, executor_.for_each(model_.pairs.size(), kLightGrain, [&](std::size_t k) {
      const LatchPairDesign& d = model_.pairs[k];
      const int arriving = d.arriving();
      const int receiving = d.receiving();
      const Eigen::Vector3d slot =
          body_position_W(receiving) + state_.motion[static_cast<std::size_t>(receiving)].q_WB * d.pair.slot_offset_m;
      near_slot_[k] = (body_position_W(arriving) - slot).squaredNorm() <= reach_m * reach_m ? 1 : 0;
    }));
  for (std::size_t k = 0; k < model_.pairs.size(); ++k) {
    const LatchPairDesign& pd = model_.pairs[k];
    LatchPairState& d = state_.pairs[k];
    const BodyDesign& a = model_.bodies[static_cast<std::size_t>(pd.body_a)];
    const BodyDesign& b = model_.bodies[static_cast<std::size_t>(pd.body_b)];
    const BodyState& sa = state_.motion[static_cast<std::size_t>(pd.body_a)];
    const BodyState& sb = state_.motion[static_cast<std::size_t>(pd.body_b)];
    const int arriving = pd.arriving();
    const int receiving = pd.receiving();
    if (d.latch.state() == LatchState::Free && !d.latch.backing_off()) {
      if (!control_step || !near_slot_[k]) continue;
      // An arriving body is drawn into one slot at a time: while another pair holds it
      // captured, its other pairs wait (two pulls towards two slots would fight).
      bool held = false;
      for (std::size_t o = 0; o < model_.pairs.size(); ++o)
        if (o != k && state_.pairs[o].latch.state() == LatchState::Captured && model_.pairs[o].arriving() == arriving)
          held = true;
      if (held) continue;
    }
    const DockingMeasure m = measure(pd.pair, a.model, sa, b.model, sb);
    const LatchStep step = d.latch.update(m, t, spec);
    switch (step.event) {
      case LatchEvent::None:
        break;
      case LatchEvent::Captured:
        if (std::isnan(d.retry_since_s)) ++state_.active_pairs;                       // a retry was counted already
        else state_.bodies[static_cast<std::size_t>(arriving)].setpoint_set = false;  // the script again
        d.retry_since_s = std::numeric_limits<double>::quiet_NaN();
        world_->set_pair_collision(a.world_index, b.world_index, false);
        d.colliding = false;
        // The pull is made in the step of its capture event (making it allocates), and acts from
        // the next step on; apply_loads removes it at the release.
        if (spec.pull == scenario::PullModel::Constraint) {
          const int arriving_w = pd.pair.arriving == 0 ? a.world_index : b.world_index;
          const int receiving_w = pd.pair.arriving == 0 ? b.world_index : a.world_index;
          d.pull = world_->add_pull(arriving_w, receiving_w, slot_pull_def(pd.pair, a.model, b.model, spec));
        }
        events_.emplace_back(event::Capture{t, pair_ids(receiving, arriving), m.axial_gap_m, m.lateral_m, m.attitude_deg,
                                            m.closing_speed_m_s});
        break;
      case LatchEvent::Released:
        // The pair stays without collisions until the body has backed off: released where the
        // pull let the two overlap, Bullet would push them apart at once.
        ++state_.captures_failed;
        events_.emplace_back(event::Release{t, pair_ids(receiving, arriving), step.reason, m.axial_gap_m});
        break;
      case LatchEvent::BackedOff:  // still active: retrying from here
        world_->set_pair_collision(a.world_index, b.world_index, true);
        d.colliding = true;
        state_.bodies[static_cast<std::size_t>(arriving)].setpoint_set = false;  // its script takes over again at the next guide ...
        d.retry_since_s = t;                     // ... approached from here at the approach speed
        d.retry_from_W = body_position_W(arriving);
        d.retry_target_W.reset();
        ++state_.retries;  // it flies its approach again from here
        events_.emplace_back(event::BackedOff{t, pair_ids(receiving, arriving), m.axial_gap_m});
        break;
      case LatchEvent::Latched:
        events_.emplace_back(event::Latch{t, pair_ids(receiving, arriving), m.axial_gap_m, m.lateral_m, m.attitude_deg});
        merge(k);
        return;  // the body list changed: the other pairs are watched again from the next step
    }
  }
}

void Simulation::merge(std::size_t pair_index) {
  const auto started = std::chrono::steady_clock::now();
  const LatchPairDesign d = model_.pairs[pair_index];
  const int receiving = d.receiving();
  const int arriving = d.arriving();
  const BodyDesign& a = model_.bodies[static_cast<std::size_t>(receiving)];
  const BodyDesign& b = model_.bodies[static_cast<std::size_t>(arriving)];
  const BodyFlight receiving_flight = state_.bodies[static_cast<std::size_t>(receiving)];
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
  // A body touching either of the two touches the merged one: not a new contact at the next step.
  for (std::uint64_t& key : state_.touching) {
    auto lo = static_cast<int>(key >> 32), hi = static_cast<int>(key & 0xffffffffu);
    if (lo == a.world_index || lo == b.world_index) lo = world_index;
    if (hi == a.world_index || hi == b.world_index) hi = world_index;
    key = (std::uint64_t(std::uint32_t(std::min(lo, hi))) << 32) | std::uint32_t(std::max(lo, hi));
  }
  std::sort(state_.touching.begin(), state_.touching.end());
  state_.touching.erase(std::unique(state_.touching.begin(), state_.touching.end()), state_.touching.end());
  std::erase_if(state_.touching, [](std::uint64_t key) { return (key >> 32) == (key & 0xffffffffu); });  // the two with each other

  model_.merged_scripts.push_back(merged_script(scenario_, *a.spec, a.model, r.model));
  model_.merge_log.push_back({static_cast<std::uint64_t>(a.id.value), static_cast<std::uint64_t>(b.id.value),
                              static_cast<std::uint64_t>(state_.next_body_id.value)});

  // The new body list: the merged body takes the lower of the two indices, the other goes; the
  // rotor bank is rebuilt in the new order and every rotor keeps its state.
  const int keep = std::min(receiving, arriving), drop = std::max(receiving, arriving);
  std::vector<BodyDesign> designs;
  std::vector<BodyFlight> flights;
  RotorBank bank;
  const double control_dt = model_.dt_s * static_cast<double>(model_.control_every);
  for (int i = 0; i < body_count(); ++i) {
    if (i == drop) continue;
    if (i == keep) {
      BodyDesign& m = designs.emplace_back(
          make_body_design(scenario_, model_.merged_scripts.back(), r.model, world_index, bank, control_dt));
      m.id = state_.next_body_id;
      ++state_.next_body_id.value;
      BodyFlight& f = flights.emplace_back();
      f.waypoint = receiving_flight.waypoint;
      f.setpoint_set = false;
      f.phase = receiving_flight.phase;  // the receiving body's: the arriving one flew in (a crashed one docks no more)
      f.idling = receiving_flight.idling;
      f.rest_z_m = receiving_flight.rest_z_m;
      continue;
    }
    BodyDesign& o = designs.emplace_back(std::move(model_.bodies[static_cast<std::size_t>(i)]));
    o.rotor_begin = bank.add_body(o.model.rotors, o.model.mass_G.com_m, scenario_.module.rotor, rotor_truths(scenario_, o.model.rotors));
    o.rotor_end = bank.size();
    flights.push_back(std::move(state_.bodies[static_cast<std::size_t>(i)]));
  }
  state_.rotors = bank.take_state(model_.rotors, state_.rotors);
  model_.rotors = std::move(bank);
  model_.bodies = std::move(designs);
  state_.bodies = std::move(flights);
  state_.motion.erase(state_.motion.begin() + drop);
  // Bullet's own state of the new body, just after: what the momentum check reads.
  state_.motion[static_cast<std::size_t>(keep)] = world_->state(world_index);
  const BodyState& after = state_.motion[static_cast<std::size_t>(keep)];
  state_.bodies[static_cast<std::size_t>(keep)].approach_stale = true;  // the next sense takes `after` if it needs it
  guide_body(model_.bodies[static_cast<std::size_t>(keep)], state_.bodies[static_cast<std::size_t>(keep)], time_s());

  // Watch the pairs again: indices above `drop` moved down by one; pairs of the two merged
  // bodies are gone, those of the merged body are new.
  // A third body that one of the two had captured stays captured by the merged body: the same
  // slot, the same latch clock, still not colliding.
  const auto renumber = [&](int i) { return i == receiving || i == arriving ? keep : (i > drop ? i - 1 : i); };
  std::vector<WatchedPair> kept, inherited;
  for (WatchedPair e : watched_pairs(model_, state_)) {
    LatchPairDesign& ed = e.design;
    const bool involved = ed.body_a == receiving || ed.body_a == arriving || ed.body_b == receiving || ed.body_b == arriving;
    if (involved && (ed.body_a == d.body_a && ed.body_b == d.body_b)) continue;  // the pair that latched
    ed.body_a = renumber(ed.body_a);
    ed.body_b = renumber(ed.body_b);
    if (ed.body_a > ed.body_b) std::swap(ed.body_a, ed.body_b);
    (involved ? inherited : kept).push_back(std::move(e));
  }
  set_watched_pairs(std::move(kept), model_, state_);
  find_docking_candidates();
  state_.active_pairs = 0;
  for (std::size_t k = 0; k < model_.pairs.size(); ++k) {
    const LatchPairDesign& ed = model_.pairs[k];
    LatchPairState& e = state_.pairs[k];
    if (ed.body_a != keep && ed.body_b != keep) {
      if (e.active()) ++state_.active_pairs;
      continue;
    }
    for (const WatchedPair& old : inherited)
      if (old.design.body_a == ed.body_a && old.design.body_b == ed.body_b && old.state.latch.state() != LatchState::Free) {
        e.latch = old.state.latch;
        e.colliding = old.state.colliding;
        const BodyDesign& ea = model_.bodies[static_cast<std::size_t>(ed.body_a)];
        const BodyDesign& eb = model_.bodies[static_cast<std::size_t>(ed.body_b)];
        world_->set_pair_collision(ea.world_index, eb.world_index, e.colliding);
        // A capture the merged body inherits: its pull for the new slot, made now, as at a capture.
        if (e.latch.state() == LatchState::Captured && scenario_.docking.pull == scenario::PullModel::Constraint) {
          e.pull = world_->add_pull(ed.pair.arriving == 0 ? ea.world_index : eb.world_index,
                                    ed.pair.arriving == 0 ? eb.world_index : ea.world_index,
                                    slot_pull_def(ed.pair, ea.model, eb.model, scenario_.docking));
        }
      }
    if (e.active()) ++state_.active_pairs;
  }
  plan_parallel_work();
  ++state_.merges;
  if (state_.assembled_s < 0.0 && assembled()) state_.assembled_s = time_s();
  merge_wall_s_.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());

  const double mass = r.model.mass_kg();
  events_.emplace_back(event::Merge{time_s(), ids_before, body_id(keep), r.model.level, r.closed_ports, r.model.modules,
                                    r.correction_m, r.correction_deg, r.linear_momentum_before_kgm_s,
                                    linear_momentum_kgm_s(mass, after), r.angular_momentum_before_kgm2_s,
                                    angular_momentum_kgm2_s(mass, r.model.mass_G.inertia_kgm2, after)});
}

template <class V>
void Simulation::visit_state(V& v) {
  engine::visit_state(v, model_, state_);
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
std::string Simulation::save_state(const ScenarioSections& sections, const LatchLoadTotals& latch_totals) const {
  StateWriter w;
  w(model_.merge_log);
  w(model_.bodies.size());
  for (const BodyDesign& b : model_.bodies) {
    w(b.id.value);
    w(b.world_index);
  }
  w(model_.pairs.size());
  for (std::size_t k = 0; k < model_.pairs.size(); ++k) {
    w(model_.pairs[k].body_a);
    w(model_.pairs[k].body_b);
    w(state_.pairs[k].pull.value);
  }
  const_cast<Simulation*>(this)->visit_state(w);
  // Beside the state (what the outputs carry across, not hashed): each body as the last step
  // began, for the latch loads of a record there, and the latch loads' totals.
  w(before_step_);
  w(before_id_.size());
  for (std::size_t i = 0; i < before_id_.size(); ++i) {
    w(before_id_[i].value);
    w(const_cast<BodyState&>(step_start_[i].motion));
    w(step_start_[i].pulled);
  }
  LatchLoadTotals totals = latch_totals;
  w(totals);
  return frame_state(sections, w.bytes());
}

// What the stepping relies on, checked in a state read back (a file with a valid checksum may
// still have been written by something else than ftasim): a value out of range is refused, not
// flown.
void Simulation::check_restored() const {
  const auto fail = [](const char* what) { throw StateFileError(std::string("it does not hold a valid state: ") + what); };
  if (!state_.rotors.fits(model_.rotors.size())) fail("its rotor arrays do not fit the model");
  if (state_.steps < 0) fail("a negative step");
  if (static_cast<int>(state_.status) < 0 || static_cast<int>(state_.status) > static_cast<int>(RunStatus::LostControl))
    fail("an unknown status");
  for (std::size_t b = 0; b < model_.bodies.size(); ++b) {
    const BodyDesign& d = model_.bodies[b];
    const BodyFlight& f = state_.bodies[b];
    const BodyState& s = state_.motion[b];
    if (!(std::abs(s.q_WB.squaredNorm() - 1.0) < 1e-9) || !(std::abs(f.approach.q_WB.squaredNorm() - 1.0) < 1e-9))
      fail("a body's attitude that is not a unit quaternion");
    if (f.waypoint != BodyFlight::kNoWaypoint && f.waypoint >= d.spec->waypoints.size()) fail("a waypoint index beyond the script");
    if (static_cast<int>(f.phase) < 0 || static_cast<int>(f.phase) > static_cast<int>(BodyPhase::Crashed)) fail("an unknown body phase");
    if (static_cast<int>(f.setpoint.guidance) < 0 || static_cast<int>(f.setpoint.guidance) > 1) fail("an unknown guidance");
  }
  for (const LatchPairState& d : state_.pairs)
    if (static_cast<int>(d.latch.state()) < 0 || static_cast<int>(d.latch.state()) > static_cast<int>(LatchState::Latched))
      fail("an unknown latch state");
  if (state_.active_pairs != count_active(state_)) fail("a count of active latch pairs that is not theirs");
  const RotorState& r = state_.rotors;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r.fault[i] > kFaultDegraded || r.known[i] > kFaultDegraded || !(r.thrust_factor[i] > 0.0 && r.thrust_factor[i] <= 1.0) ||
        !(r.known_factor[i] > 0.0 && r.known_factor[i] <= 1.0))
      fail("a rotor fault that is not one");
  const auto total = static_cast<std::int32_t>(model_.rotors.size());
  for (const PendingFault& f : state_.faults) {
    if (f.mode < kFaultOff || f.mode > kFaultDegraded || f.detection > static_cast<std::uint8_t>(scenario::FaultDetection::Never) ||
        !(f.factor > 0.0 && f.factor <= 1.0) || f.rotors.empty() || (f.detected && !f.struck))
      fail("a pending rotor fault that is not one");
    for (std::size_t k = 0; k < f.rotors.size(); ++k)
      if (f.rotors[k] < 0 || f.rotors[k] >= total || (k > 0 && f.rotors[k] <= f.rotors[k - 1]))
        fail("a pending rotor fault on rotors that do not exist");
  }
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
  model_.merged_scripts.clear();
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
    model_.merged_scripts.push_back(merged_script(scenario_, *spec_of[m.receiving], *model_of[m.receiving], merged.model));
    model_of.push_back(std::move(merged.model));
    spec_of.push_back(&model_.merged_scripts.back());
    model_of[m.receiving].reset();  // merged away: no body has it any more
    model_of[m.arriving].reset();
  }
  // The bodies flying now, in their order, each with its rotors in the bank in that order.
  const std::size_t n = r.word();
  if (n == 0 || n > model_of.size()) throw StateFileError("damaged: its body count does not fit");
  const double control_dt = model_.dt_s * static_cast<double>(model_.control_every);
  std::vector<BodyDesign> bodies;
  RotorBank bank;
  std::vector<int> world_indices;
  model_.module_count = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t id = r.word();
    const std::int64_t world_index = static_cast<std::int64_t>(r.word());
    // Each body has one world index, handed out in order: the initial bodies, then one per merge.
    if (id >= model_of.size() || !model_of[id] || world_index < 0 || world_index >= static_cast<std::int64_t>(model_of.size()) ||
        std::find(world_indices.begin(), world_indices.end(), world_index) != world_indices.end())
      throw StateFileError("damaged: a body it lists does not exist");
    world_indices.push_back(static_cast<int>(world_index));
    bodies.push_back(make_body_design(scenario_, *spec_of[id], *model_of[id], static_cast<int>(world_index), bank, control_dt));
    bodies.back().id = BodyId{static_cast<std::int32_t>(id)};
    model_.module_count += static_cast<int>(bodies.back().model.modules.size());
    model_of[id].reset();  // one body each
  }
  model_.bodies = std::move(bodies);
  model_.rotors = std::move(bank);
  state_.motion.assign(n, BodyState{});
  state_.bodies.assign(n, BodyFlight{});
  // The latch pairs watched, each with its pair recomputed from the two models.
  const std::size_t pairs = r.word();
  if (pairs > n * n) throw StateFileError("damaged: its latch pair count does not fit");
  model_.pairs.clear();
  state_.pairs.clear();
  for (std::size_t k = 0; k < pairs; ++k) {
    LatchPairDesign d;
    d.body_a = static_cast<int>(static_cast<std::int64_t>(r.word()));
    d.body_b = static_cast<int>(static_cast<std::int64_t>(r.word()));
    LatchPairState p;
    p.pull = PullId{static_cast<std::int32_t>(static_cast<std::int64_t>(r.word()))};
    if (p.pull.value < kNoPull.value) throw StateFileError("damaged: a latch pair's pull id is negative");
    if (d.body_a < 0 || d.body_b <= d.body_a || d.body_b >= static_cast<int>(n))
      throw StateFileError("damaged: a latch pair names bodies that do not exist");
    const std::optional<DockingPair> pair = docking_pair(model_.bodies[static_cast<std::size_t>(d.body_a)].model,
                                                         model_.bodies[static_cast<std::size_t>(d.body_b)].model,
                                                         scenario_.assembly.level);
    if (!pair) throw StateFileError("it does not fit this scenario: a latch pair it watches cannot dock here");
    d.pair = *pair;
    model_.pairs.push_back(d);
    state_.pairs.push_back(std::move(p));
  }
  visit_state(r);
  std::int64_t before_step = -1;
  std::size_t kept = 0;
  r(before_step);
  r(kept);
  if (kept > model_.bodies.size() || before_step > state_.steps) throw StateFileError("damaged: its step-start states do not fit it");
  std::vector<BodyId> before_id(kept);
  std::vector<StepStart> step_start(kept);
  for (std::size_t i = 0; i < kept; ++i) {
    std::int32_t id = -1;
    r(id);
    before_id[i] = BodyId{id};
    r(step_start[i].motion);
    r(step_start[i].pulled);
  }
  r(restored_latch_totals_);
  if (!r.at_end()) throw StateFileError("damaged: bytes beyond its state");
  check_restored();
  if (state_.steps >= model_.total_steps)
    throw StateFileError(fmt::format("its time {:.9g} s is not before sim.duration_s {:.9g} s", time_s(), scenario_.sim.duration_s));
  if (state_.done) throw StateFileError("its run had ended");
  // The world's counts: a body index per body made; pull ids, of which a step makes at most one
  // per latch pair (a capture), below the pulls handed out.
  if (restored_world_.bodies_added != static_cast<int>(model_of.size()))
    throw StateFileError("it does not hold a valid state: the world's body count is not that of its bodies and merges");
  const std::int64_t most_pulls =
      (state_.steps + 1) * static_cast<std::int64_t>(std::max<std::size_t>(1, model_.pairs.size()) + log.size());
  if (restored_world_.pulls_added < 0 || restored_world_.pulls_added > most_pulls)
    throw StateFileError("it does not hold a valid state: more pulls than captures could have made");
  for (const LatchPairState& p : state_.pairs)
    if (p.pull.value >= restored_world_.pulls_added) throw StateFileError("damaged: a latch pair's pull id was never handed out");
  // The touching pairs: sorted, each once, of two different bodies handed out (note_collisions
  // searches them).
  for (std::size_t i = 0; i < state_.touching.size(); ++i) {
    const std::uint64_t key = state_.touching[i];
    const auto lo = static_cast<std::int64_t>(key >> 32), hi = static_cast<std::int64_t>(key & 0xffffffffu);
    if (!(lo < hi) || hi >= restored_world_.bodies_added || (i > 0 && !(state_.touching[i - 1] < key)))
      throw StateFileError("damaged: the touching body pairs are not sorted pairs of bodies handed out");
  }
  // Bullet's world, new: the bodies at their indices in about their poses, the live pulls in the
  // solver's order, then the state exactly (PhysicsWorld::restore_state).
  if (world_->bodies_added() > 0) world_ = std::make_unique<PhysicsWorld>(model_.dt_s, field_of(scenario_));
  std::vector<std::size_t> by_index(n);
  for (std::size_t i = 0; i < n; ++i) by_index[i] = i;
  std::sort(by_index.begin(), by_index.end(), [&](std::size_t x, std::size_t y) {
    return model_.bodies[x].world_index < model_.bodies[y].world_index;
  });
  for (const std::size_t b : by_index)
    world_->add_body_at(model_.bodies[b].world_index, model_.bodies[b].model, state_.motion[b], scenario_.assembly.representation);
  for (const int handle : restored_world_.pull_order) {
    std::size_t k = 0;
    while (k < state_.pairs.size() && state_.pairs[k].pull != PullId{handle}) ++k;
    if (k == state_.pairs.size()) throw StateFileError("damaged: a pull holds no latch pair");
    const LatchPairDesign& d = model_.pairs[k];
    const BodyDesign& a = model_.bodies[static_cast<std::size_t>(d.body_a)];
    const BodyDesign& b = model_.bodies[static_cast<std::size_t>(d.body_b)];
    world_->restore_pull(PullId{handle}, d.pair.arriving == 0 ? a.world_index : b.world_index,
                         d.pair.arriving == 0 ? b.world_index : a.world_index,
                         slot_pull_def(d.pair, a.model, b.model, scenario_.docking));
  }
  world_->restore_state(restored_world_);
  restored_world_ = WorldState{};
  plan_parallel_work();  // reads the world (which bodies are links)
  // The step-start states for the record at this step (outputs.latch_loads), as the saved run had them.
  before_step_ = before_step;
  step_start_.assign(step_start.begin(), step_start.end());
  before_id_.assign(before_id.begin(), before_id.end());
  step_start_.reserve(model_.bodies.size());
  before_id_.reserve(model_.bodies.size());
  restored_at_step_ = state_.steps;
  if (scenario_.docking.pull == scenario::PullModel::Constraint)
    for (const LatchPairState& p : state_.pairs)
      if (p.latch.state() == LatchState::Captured && !world_->has_pull(p.pull))
        throw StateFileError("it does not hold a valid state: a captured latch pair without its pull");
  for (std::size_t b = 0; b < n; ++b) {
    const BodyState s = world_->state(model_.bodies[b].world_index);
    const BodyState& m = state_.motion[b];
    if (s.com_W != m.com_W || s.q_WB.coeffs() != m.q_WB.coeffs() || s.velocity_W != m.velocity_W || s.omega_W != m.omega_W)
      throw StateFileError("damaged: a body's state and its Bullet base disagree");
  }
  model_.merge_log = std::move(log);
  // The faults armed by the last step's start: the others are this scenario's to arm.
  if (state_.steps > 0) {
    const double last_start_s = static_cast<double>(state_.steps - 1) * model_.dt_s;
    while (faults_armed_ < fault_order_.size() && scenario_.faults[fault_order_[faults_armed_]].armed_s() <= last_start_s)
      ++faults_armed_;
  }
  events_.clear();  // the restored run's events are those after the state's time
  merge_wall_s_.clear();
  profile_ = StageProfile{};
}

bool Simulation::assembled() const {
  // One body holds the whole target (spares never dock, so its modules are the target's); the
  // spares left over are bodies of their own.
  const std::int64_t target = assembly::modules_in_level(scenario_.assembly.level);
  for (std::size_t bi = 0; bi < model_.bodies.size(); ++bi)
    if (static_cast<std::int64_t>(model_.bodies[bi].model.modules.size()) == target)
      return true;
  return false;
}

Simulation::SlotErrors Simulation::slot_errors() const {
  // The target assembly placed on the body that holds module 0.
  SlotErrors out;
  const int target = scenario_.assembly.level;
  std::size_t ref = 0;
  for (std::size_t bi = 0; bi < model_.bodies.size(); ++bi)
    for (const assembly::ModuleId m : model_.bodies[bi].model.modules)
      if (m.value == 0) ref = bi;
  const BodyDesign& r = model_.bodies[ref];
  const BodyState& rs = state_.motion[ref];
  const double unit_m = assembly::module_geometry(scenario_.module).submodule_circumradius_m;
  const auto spare_from = static_cast<std::int32_t>(assembly::modules_in_level(target));
  const assembly::LatticePoint ref_centre = assembly::group_centre_lattice(r.model.level, r.model.first_module, target);
  const Eigen::Vector3d ref_G = body_position_W(static_cast<int>(ref));
  for (std::size_t bi = 0; bi < model_.bodies.size(); ++bi) {
    const BodyDesign& b = model_.bodies[bi];
    const BodyState& s = state_.motion[bi];
    const double attitude_deg = rs.q_WB.angularDistance(s.q_WB) * 180.0 / std::numbers::pi;
    for (std::size_t i = 0; i < b.model.modules.size(); ++i) {
      if (b.model.modules[i].value >= spare_from) continue;  // a spare has no slot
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
