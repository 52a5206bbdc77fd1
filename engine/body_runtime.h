// A flying body's design (Model), flight state (State) and control scratch, and the guide / control / load steps that the engine and the MuJoCo baseline share.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "assembly/allocation.h"
#include "assembly/flight_spline.h"
#include "engine/body_id.h"
#include "engine/body_model.h"
#include "engine/body_state.h"
#include "engine/lqr_controller.h"
#include "engine/pid_controller.h"
#include "engine/rotor_bank.h"
#include "engine/scenario.h"

namespace ftasim::engine {

// Where a body is: in the air, resting on the ground (started there or landed), or crashed (lying
// on the ground, its rotors stopped, out of the flight for good).
enum class BodyPhase { Flying, Resting, Crashed };

// What a flying body is (the Model's, constant between two merges): its id, compiled model and
// script, its index in Bullet's world, where its rotors sit in the bank, its allocator and its
// controller's design.
struct BodyDesign {
  // Stable for the body's life, never reused (engine/body_id.h).
  BodyId id;
  BodyModel model;
  const scenario::InitialBody* spec = nullptr;
  int world_index = 0;
  std::size_t rotor_begin = 0, rotor_end = 0;
  std::optional<assembly::Allocator> allocator;
  std::optional<CascadedPid> pid;     // the controller: one of these two
  std::optional<LqrController> lqr;
  // `path: spline`: the curve through the start pose and the waypoints (compiled with the body).
  std::optional<assembly::FlightSpline> spline;

  std::size_t rotor_count() const { return rotor_end - rotor_begin; }
};

// What changes of a flying body while it flies (the State's, with its pose and velocities, which
// the State keeps apart: State::motion).
struct BodyFlight {
  Eigen::Vector4d wrench_cmd = Eigen::Vector4d::Zero();      // thrust [N], torques [N m], body frame
  bool saturated = false;
  static constexpr std::size_t kNoWaypoint = static_cast<std::size_t>(-1);
  std::size_t waypoint = kNoWaypoint;  // index of the waypoint in force, none before the first
  bool setpoint_set = false;           // `setpoint` holds the target of `waypoint`
  Setpoint setpoint;
  PidState pid;                        // the PID's integrators (zero under the LQR)
  BodyPhase phase = BodyPhase::Flying;
  bool idling = false;  // resting with its rotors at idle and its controller reset
  double rest_z_m = 0;  // the height of its geometric centre when it came to rest
  // The state after the last step in which the ground did not push it: a touchdown's approach
  // speed is measured from it (after the solver's first push the body has already slowed).
  // Stale while the body is far from the ground (no contact manifold): then the state before a
  // step is that state, and sense takes it just before it is overwritten, only for a body whose
  // step found the ground (copying every body's state every step cost 1024 free bodies 5 %).
  BodyState approach;
  bool approach_stale = true;
};

// A body's scratch for control (sized once, so the step allocates nothing): neither model nor
// state, as nothing in it survives from one control step to the next. The squared bounds are a
// cache of the rotors' bounds (RotorState::bounds_version); the engine's allocators start cold
// at every call (AllocatorOptions::warm_start off), so their workspace carries nothing either.
struct BodyWork {
  // The allocation's variables F = f w^2 with f the thrust factor the controller knows of (1,
  // or a known degraded rotor's): bounds and the result, rad^2/s^2.
  std::vector<double> lower_F, upper_F, out_F;
  std::vector<double> known_factor;   // f per rotor
  std::vector<double> preferred_F;    // f w^2 now, when some f is not 1
  bool any_factor = false;            // some rotor's f is not 1
  std::uint64_t bounds_version = static_cast<std::uint64_t>(-1);  // of the above
  assembly::AllocatorWorkspace allocation;
};

// The pose and velocity a body starts with: its geometric centre at position_m, attitude rpy_deg,
// velocities as given (angular velocity in body axes).
BodyState initial_state(const BodyModel& model, const scenario::InitialBody& init);

// A body's design: appends its rotors to `rotors` and builds its allocator and the scenario's
// controller (PID or LQR) for a control period of control_dt_s. Its id is left to the caller.
// The spline a `path: spline` body flies: its start pose at t = 0 (unless its first waypoint is
// at 0), then its waypoints' positions and yaws at their times (docs/scenarios.md).
assembly::FlightSpline flight_spline_of(const scenario::InitialBody& init);
// Each rotor's truth (the scenario's `uncertainty` of its module, by flat id), in `rotors`' order;
// empty when the scenario has none.
std::vector<RotorTruth> rotor_truths(const scenario::Scenario& scenario, std::span<const assembly::Rotor> rotors);

BodyDesign make_body_design(const scenario::Scenario& scenario, const scenario::InitialBody& init, BodyModel model,
                            int world_index, RotorBank& rotors, double control_dt_s);
// Its control scratch, sized for its rotors.
BodyWork make_body_work(const BodyDesign& b);

// The scenario's LQR for this body (weights controller.lqr, torque authority of its rotors
// between their speed bounds). Throws std::invalid_argument when the weights give no
// stabilising gain.
LqrController design_body_lqr(const scenario::Scenario& scenario, const BodyModel& model);
// The same with the body's effectiveness matrix already built (the allocator's).
LqrController design_body_lqr(const scenario::Scenario& scenario, const BodyModel& model,
                              const assembly::Effectiveness& effectiveness);

// The geometric centre of the body in state s.
Eigen::Vector3d body_position_W(const BodyDesign& b, const BodyState& s);

// Guidance at time t, by the body's path (scenario::Path). Steps: the start pose until the first
// waypoint, then the waypoint in force (each holds until the next one's t_s); the setpoint is
// rebuilt only when the waypoint changes. Linear: the reference moves at the segment's constant
// velocity (setpoint.velocity_W) from the start pose at t = 0 to waypoint 0 at its t_s, then from
// each waypoint to the next, and holds the last one (velocity zero); each call recomputes only
// the interpolated position and yaw, and in attitude guidance the attitude while the segment
// turns it. Returns true when a waypoint (the first included) takes over at this call (for
// linear: when the reference reaches it).
bool guide_body(const BodyDesign& b, BodyFlight& flight, double t_s);

// Closed-loop control: the controller's wrench, then the allocation nearest the rotors' current
// speeds (plus the bearing-friction feedforward the w^2 model lacks) into the rotors' commands.
void control_body(const BodyDesign& b, BodyFlight& f, BodyWork& work, const BodyState& s, const RotorBank& bank,
                  RotorState& rotors);

// The collapsed body's loads for this step, about its com in frame B: advances its rotors' motors
// by dt (RotorBank::advance) and adds the drag of its modules.
Wrench body_loads_B(const BodyDesign& b, const BodyState& s, const assembly::DragSpec& drag, RotorBank& bank,
                    RotorState& rotors, double dt_s);

// The angle between the body's z axis and the world's, degrees.
double tilt_deg(const Eigen::Quaterniond& q_WB);

}  // namespace ftasim::engine
