// engine::State: everything of a simulation that changes while it steps, and its one field list (hash, save, restore).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "engine/body_id.h"
#include "engine/body_runtime.h"
#include "engine/body_state.h"
#include "engine/docking.h"
#include "engine/model.h"
#include "engine/rotor_state.h"
#include "engine/run_status.h"
#include "engine/slot_pull.h"

namespace ftasim::engine {

// What changes of a latch pair (Model::pairs holds which bodies and which slot).
struct LatchPairState {
  LatchPair latch;
  bool colliding = true;  // false while captured
  // docking.pull constraint: the PhysicsWorld pull while captured (kNoPull, or a handle that the
  // world removed with a merged body, when there is none yet).
  PullId pull;
  // After backing off, the arriving body flies back in from its stand-off point towards its
  // script's target at docking.approach_speed_m_s, from retry_since_s (NaN: not retrying).
  double retry_since_s = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d retry_from_W = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> retry_target_W;  // the script's target, taken when the retry starts
  // Captured, backing off or retrying: looked at every step (the others on control steps).
  bool active() const { return latch.state() != LatchState::Free || latch.backing_off() || !std::isnan(retry_since_s); }
};

// A fault of the scenario's `faults` once armed (its time and rotors drawn): until it has
// struck and the controller has learnt of it (or for good, with detection never: kept so that a
// continued run shows it).
struct PendingFault {
  double t_s = 0.0;                                               // when it strikes
  double detect_s = std::numeric_limits<double>::infinity();      // when it is detected (inf: never)
  std::vector<std::int32_t> rotors;                               // flat ids, ascending
  std::uint8_t mode = kFaultOff;                                  // RotorFault
  double speed_rad_s = std::numeric_limits<double>::quiet_NaN();  // stuck: NaN for the speed it has
  double factor = 1.0;                                            // degraded
  std::uint8_t detection = 0;                                     // scenario::FaultDetection
  bool struck = false, detected = false;
};

template <class V>
void visit_fields(V& v, PendingFault& f) {
  v(f.t_s);
  v(f.detect_s);
  v(f.rotors);
  v(f.mode);
  v(f.speed_rad_s);
  v(f.factor);
  v(f.detection);
  v(f.struck);
  v(f.detected);
}

// Bullet is the integrator behind the adapter (engine/bullet/physics_world.h): `motion` is its
// state of each body as sensed after the last step, and what Bullet keeps besides (its raw base
// states and contact manifolds with their warm-start impulses) is saved and restored through the
// adapter (engine/world_state.h), after this field list.
struct State {
  std::int64_t steps = 0;  // physics steps taken; the time is steps * Model::dt_s
  bool done = false;
  RunStatus status = RunStatus::Ok;
  // The run's accumulators and counts.
  double max_tilt_deg = 0.0;
  double max_yaw_rate_deg_s = 0.0;  // |rate about the body's z axis|, the largest of any flying body
  int merges = 0, captures_failed = 0, bodies_crashed = 0;
  int collisions = 0, retries = 0;  // Simulation::collisions, retries
  double assembled_s = -1.0;        // the time of the merge that completed the target; -1: not yet
  // The body pairs in contact after the last step (world indices, PhysicsWorld's pair keys): each
  // from when it touched (touching_pairs) while Bullet keeps a point between them (near_pairs).
  // A touching pair not in it before is a new contact.
  std::vector<std::uint64_t> touching;
  int active_pairs = 0;      // pairs for which LatchPairState::active(): the others are looked at on control steps
  BodyId next_body_id{0};    // the id of the next body made
  std::vector<BodyState> motion;     // per body (Model::bodies' order): pose and velocities
  std::vector<BodyFlight> bodies;    // per body: phase, script progress, setpoint, controller, ground
  RotorState rotors;                 // per rotor (Model::rotors' order)
  std::vector<LatchPairState> pairs;  // per latch pair (Model::pairs' order)
  // Rotor faults: the faults stream's draws so far (RandomStream), and the faults armed and not
  // yet done with, in the order armed.
  std::uint64_t fault_draws = 0;
  std::vector<PendingFault> faults;
};

template <class V>
void visit_fields(V& v, BodyState& s) {
  v(s.com_W);
  v(s.q_WB);
  v(s.velocity_W);
  v(s.omega_W);
}

template <class V>
void visit_fields(V& v, Setpoint& s) {
  v(s.guidance);
  v(s.position_W);
  v(s.velocity_W);
  v(s.acceleration_W);
  v(s.yaw_rad);
  v(s.attitude_WB);
}

// The State's one field list, for StateHash, StateWriter and StateReader (engine/state_hash.h):
// every field of `s` in a fixed order, with the model's counts and ids as v.fixed() (written like
// values, checked on reading). A new State field goes here or it is neither hashed nor saved.
template <class V>
void visit_state(V& v, const Model& m, State& s) {
  v(s.steps);
  v(s.done);
  v(s.status);
  v(s.max_tilt_deg);
  v(s.max_yaw_rate_deg_s);
  v(s.merges);
  v(s.captures_failed);
  v(s.bodies_crashed);
  v(s.collisions);
  v(s.retries);
  v(s.assembled_s);
  v(s.touching);
  v(s.active_pairs);
  v(s.next_body_id.value);
  v.fixed(m.bodies.size());
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    const BodyDesign& d = m.bodies[b];
    BodyFlight& f = s.bodies[b];
    v.fixed(d.id.value);
    v.fixed(d.rotor_begin);
    v.fixed(d.rotor_end);
    v(s.motion[b]);
    v(f.phase);
    v(f.idling);
    v(f.rest_z_m);
    v(f.approach_stale);
    v(f.approach);
    v(f.waypoint);
    v(f.setpoint_set);
    v(f.setpoint);
    v(f.wrench_cmd);
    v(f.saturated);
    v(f.pid);
  }
  // The rotors' flat ids are the model's (the layout): written, checked on reading.
  v.fixed(m.rotors.size());
  for (const std::int32_t id : m.rotors.rotor_id()) v.fixed(static_cast<std::uint64_t>(static_cast<std::int64_t>(id)));
  v(s.rotors);
  v.fixed(m.pairs.size());
  for (std::size_t k = 0; k < m.pairs.size(); ++k) {
    LatchPairState& p = s.pairs[k];
    v.fixed(static_cast<std::uint64_t>(m.pairs[k].body_a));
    v.fixed(static_cast<std::uint64_t>(m.pairs[k].body_b));
    p.latch.visit_state(v);
    v(p.colliding);
    v(p.retry_since_s);
    v(p.retry_from_W);
    v(p.retry_target_W);
  }
  v(s.fault_draws);
  v(s.faults);
}

}  // namespace ftasim::engine
