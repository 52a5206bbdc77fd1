// Scenario: the plain, editable description of one run (the Spec the engine compiles), filled by tools/scenario from a file.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "assembly/module_spec.h"

namespace ftasim::scenario {

inline constexpr const char* kFormat = "ftasim/1";
inline constexpr int kMaxLevel = 6;  // 4^6 modules, 16 384 rotors

enum class Representation { Collapsed, Links };  // one body with a compound collider, or one multibody

// Where the target assembly is to be (`assembly.goal`): its geometric centre and heading. With a
// goal the scenario is a self-assembly: the planner assigns the modules to the slots and flies
// them there (planning/assembly_plan.h).
struct GoalSpec {
  std::array<double, 3> position_m = {0.0, 0.0, 3.0};
  double yaw_deg = 0.0;

  bool operator==(const GoalSpec&) const = default;
};

struct AssemblySpec {
  int level = 0;  // the target assembly: 4^level modules
  Representation representation = Representation::Collapsed;
  std::optional<GoalSpec> goal;

  bool operator==(const AssemblySpec&) const = default;
};

// Where a body is told to go: one entry of its scripted reference, reached at t_s (see Path for
// what the reference does between waypoints).
struct Waypoint {
  double t_s = 0.0;
  std::array<double, 3> position_m = {0.0, 0.0, 0.0};  // geometric centre (position guidance; its z also in attitude guidance)
  double yaw_deg = 0.0;                                // heading (position guidance)
  std::array<double, 3> rpy_deg = {0.0, 0.0, 0.0};     // attitude (attitude guidance)
  // From t_s on, the reference descends straight down from position_m at half of
  // sim.landing_speed_m_s until the body has landed; then its rotors idle.
  bool land = false;

  bool operator==(const Waypoint&) const = default;
};

// Position: track waypoints' position and yaw. Attitude: track their roll, pitch and yaw while
// holding the waypoint's altitude (for attitude-step responses).
enum class Guidance { Position, Attitude };

// How the reference moves between waypoints. Steps: each waypoint holds from its t_s until the
// next one's (the reference jumps). Linear: the reference moves at constant velocity from each
// waypoint (the body's start pose at t = 0 for the first) to the next, arriving at its t_s, and
// holds the last one; positions, yaw_deg and (attitude guidance) rpy_deg are interpolated as
// written (0 -> 360 deg of yaw is a full turn).
// Smooth: like Linear, the reference moves from each waypoint to the next, but along the
// minimum-jerk profile s = 10 u^3 - 15 u^4 + 6 u^5 of the segment's time fraction u: it starts
// and stops with zero velocity and acceleration (1.875 times the mean speed at mid-segment),
// so a body arrives without the overshoot a linear path's velocity step causes.
// Spline: through all its waypoints (and the start pose at t = 0) on one clamped C2 cubic
// spline (assembly/flight_spline.h) without stopping at them: it starts from rest, stops only at
// the last waypoint and where a waypoint repeats the one before (a stop held until the repeat),
// and its velocity and acceleration are fed forward as a smooth path's. Position guidance only.
// The planner's transfers are written as spline paths.
enum class Path { Steps, Linear, Smooth, Spline };

// What a rotor fault does to the rotor: `Off` stops driving it (it spins down through the motor
// lag and gives no thrust), `Stuck` holds it at one speed whatever it is commanded, `Degraded`
// multiplies its thrust and reaction torque by a factor in (0, 1).
enum class FaultMode { Off, Stuck, Degraded };

// A fault a module of a self-assembly is known to have from the start (`initial[i].faults`,
// `scatter.faulty`): rotor k (0..3) off, or degraded to `factor` of its thrust and reaction
// torque; applied at t = 0 and known to the controller at once (detection: immediate). The
// planner places such modules where the assembly keeps the most control margin.
struct KnownFault {
  int k = 0;
  FaultMode mode = FaultMode::Off;
  double factor = 0.5;  // degraded

  bool operator==(const KnownFault&) const = default;
};

// One body at the start: an assembled `level`-assembly made of modules
// first_module .. first_module + 4^level - 1 (first_module a multiple of 4^level),
// or a free module when level is 0.
struct InitialBody {
  int level = 0;
  int first_module = 0;
  // `first_module: free` (self-assembly only): the planner chooses the module's slot.
  bool free_slot = false;
  std::array<double, 3> position_m = {0.0, 0.0, 0.0};  // geometric centre of the body, world frame
  std::array<double, 3> rpy_deg = {0.0, 0.0, 0.0};     // roll, pitch, yaw (Z-Y-X)
  std::array<double, 3> velocity_m_s = {0.0, 0.0, 0.0};         // world frame
  std::array<double, 3> angular_velocity_rad_s = {0.0, 0.0, 0.0};  // body frame
  Guidance guidance = Guidance::Position;
  Path path = Path::Steps;
  // Resting on the ground at the start, rotors idle (the loader puts position_m[2] where its
  // lowest collider touches: resting_centre_height_m).
  bool on_ground = false;
  // Empty once loaded only if the file gave none: then the body holds its starting position and yaw.
  std::vector<Waypoint> waypoints;
  std::vector<KnownFault> faults;  // self-assembly only: the module's known faults

  bool operator==(const InitialBody&) const = default;
};

// A rigid point mass fixed at one vertex of one module.
struct Payload {
  std::string name;
  double mass_kg = 0.0;
  int module = 0;  // module id
  int vertex = 4;  // 1..4: the module vertex in direction p_1..p_4 (4 = top)

  bool operator==(const Payload&) const = default;
};

// When the controller learns of it: at once, `delay_s` later, or never (then the allocator goes
// on commanding the rotor as if it were healthy).
enum class FaultDetection { Immediate, Delayed, Never };
// Their words in scenario files, events and the resolved file.
inline const char* fault_mode_word(FaultMode m) {
  return m == FaultMode::Stuck ? "stuck" : m == FaultMode::Degraded ? "degraded" : "off";
}
inline const char* fault_detection_word(FaultDetection d) {
  return d == FaultDetection::Delayed ? "delayed" : d == FaultDetection::Never ? "never" : "immediate";
}
// Which rotors one fault hits.
enum class FaultPick { Rotors, ModuleRotor, Module, Random };

// One entry of `faults`: at t_s, or at a seeded uniform time in [from_s, to_s] (random_time),
// the rotors picked (flat ids 4 module + k; rotor k of one module; all four of one module; or
// `random` distinct rotors drawn with the seed) get the fault.
struct FaultSpec {
  bool random_time = false;
  double t_s = 0.0;                 // when !random_time
  double from_s = 0.0, to_s = 0.0;  // when random_time
  FaultPick pick = FaultPick::Rotors;
  std::vector<int> rotors;          // FaultPick::Rotors: flat ids, distinct
  int module = 0, k = 0;            // ModuleRotor (module, k) and Module (module)
  int random = 0;                   // Random: how many
  FaultMode mode = FaultMode::Off;
  std::optional<double> speed_rad_s;  // Stuck: the speed it holds (none: the speed it had)
  double factor = 0.5;                // Degraded: the thrust and reaction factor
  FaultDetection detection = FaultDetection::Immediate;
  double delay_s = 0.0;               // Delayed: after the fault
  // When the entry's draws are made and its fault is scheduled: at t_s, or when its window opens.
  double armed_s() const { return random_time ? from_s : t_s; }

  bool operator==(const FaultSpec&) const = default;
};

// The cascaded controller of the prototype: position -> attitude -> body rate, gains in units of
// the body's own mass and inertia (so that the same numbers fly every level; see docs/control.md).
struct PidSpec {
  double position_kp_per_s2 = 2.0;   // commanded acceleration per metre of position error
  double position_kd_per_s = 2.8;    // per m/s of velocity error
  double position_ki_per_s3 = 0.15;  // per metre-second of integrated error
  double max_tilt_deg = 30.0;        // limit on the commanded thrust direction
  double attitude_kp_per_s = 8.0;    // commanded roll/pitch rate per radian of attitude error
  double yaw_kp_per_s = 3.0;         // commanded yaw rate per radian of heading error
  double max_rate_rad_s = 3.0;       // limit on commanded body rates
  double rate_kp_per_s = 25.0;       // commanded angular acceleration per rad/s of rate error
  double rate_ki_per_s2 = 5.0;       // per radian of integrated rate error

  bool operator==(const PidSpec&) const = default;
};

// The LQR's weights by Bryson's rule: each state and input weight is 1 / (its acceptable size)^2.
struct LqrSpec {
  double position_m = 0.1;
  double velocity_m_s = 0.1;
  double tilt_deg = 5.0;     // roll and pitch
  double yaw_deg = 5.0;
  double rate_deg_s = 20.0;  // p, q, r
  double thrust_fraction = 0.5;  // acceptable thrust change over the hover thrust m g
  double torque_fraction = 0.5;  // acceptable torque over the axis' torque authority

  bool operator==(const LqrSpec&) const = default;
};

enum class ControllerType { Pid, Lqr };

struct ControllerSpec {
  ControllerType type = ControllerType::Pid;
  PidSpec pid;
  LqrSpec lqr;

  bool operator==(const ControllerSpec&) const = default;
};

// How a capture's pull is made: a soft six-row Bullet constraint between the pair
// (engine/bullet/slot_pull_constraint.h), or the engine's own spring-damper wrench applied as forces
// (engine/docking.h coupling_wrench). The same law and bounds either way.
enum class PullModel { Constraint, Wrench };

// In-flight docking: the latch at every port of the target assembly (engine/docking.h). A body
// arriving into its slot is captured inside the capture envelope, drawn in by a soft, bounded
// pull, and latched once inside the latch gate for latch_hold_s; a capture that does not close
// is released, and the body backs off to its stand-off point before it may try again.
// Gaps are along the slot axis p_i, misalignment across it (see docs/scenarios.md, `docking`).
struct DockingSpec {
  // Capture envelope: all at once.
  double capture_gap_m = 0.03;              // |axial gap| to the slot
  double capture_lateral_m = 0.03;          // misalignment across the slot axis
  double capture_attitude_deg = 5.0;        // relative attitude to the slot's
  double capture_closing_speed_m_s = 0.15;  // |axial relative speed|
  double capture_rate_deg_s = 10.0;         // relative angular rate
  // The soft pull while captured: a spring-damper on the pose error with natural frequency
  // pull_frequency_rad_s and damping ratio pull_damping_ratio on the pair's relative motion (so
  // the same numbers dock every level), its force and torque bounded by these; `pull` (below)
  // says how it is made.
  double pull_force_N = 2.0;
  double pull_torque_Nm = 0.1;
  double pull_frequency_rad_s = 4.0;
  double pull_damping_ratio = 1.0;
  // Latch gate, held for latch_hold_s without a break.
  double latch_gap_m = 0.005;               // |axial gap| and lateral misalignment, each
  double latch_attitude_deg = 0.5;
  double latch_speed_m_s = 0.05;            // relative speed at the slot point
  double latch_hold_s = 0.1;
  // Release: no latch within capture_timeout_s of the capture, or |axial gap| beyond release_gap_m.
  double capture_timeout_s = 3.0;
  double release_gap_m = 0.05;
  double standoff_m = 0.5;  // after a release, back off to this axial gap before trying again
  double approach_speed_m_s = 0.1;  // and fly back in from there at this speed
  PullModel pull = PullModel::Constraint;  // last: the numbers above keep their positions

  bool operator==(const DockingSpec&) const = default;
};

// Commanded rotor speeds against time, for open-loop runs (no controller): row i holds from
// t_s[i] until t_s[i + 1]; speed_rad_s is row-major, one column per flat rotor index.
struct RotorCommandTable {
  std::string file;  // as written in the scenario (relative to the scenario file's folder)
  std::vector<double> t_s;
  std::vector<double> speed_rad_s;
  std::size_t rotors = 0;
  bool empty() const { return t_s.empty(); }

  bool operator==(const RotorCommandTable&) const = default;
};

struct SimSpec {
  double duration_s = 10.0;
  double physics_rate_hz = 1000.0;
  double control_rate_hz = 500.0;  // physics rate is an integer multiple of it
  double record_rate_hz = 50.0;    // physics rate is an integer multiple of it
  std::uint64_t seed = 1;
  RotorCommandTable rotor_commands;  // `rotor_commands: FILE`; when given, no controller runs
  // A ground contact slower than landing_speed_m_s (the touching point's approach speed) with the
  // body tilted less than landing_tilt_deg is a landing; anything harder is a crash of that body.
  double landing_speed_m_s = 0.5;
  double landing_tilt_deg = 15.0;
  bool stop_on_crash = false;  // end the run at the first crash (else when no body flies any more)

  bool operator==(const SimSpec&) const = default;
};

// A static obstacle of the field (`obstacles:`): a box (its centre, its full lengths along its own
// axes, turned by yaw_deg about the vertical) or a vertical cylinder (its centre, radius and
// height). Bodies collide with it as with the ground; the planner keeps clear of it.
enum class ObstacleShape { Box, Cylinder };
struct Obstacle {
  ObstacleShape shape = ObstacleShape::Box;
  std::array<double, 3> centre_m = {0.0, 0.0, 0.0};
  std::array<double, 3> size_m = {1.0, 1.0, 1.0};  // box
  double yaw_deg = 0.0;                           // box
  double radius_m = 0.5;                          // cylinder
  double height_m = 1.0;                          // cylinder

  bool operator==(const Obstacle&) const = default;
};

// The planner's settings (`planning:`, docs/scenarios.md): which OMPL planner, how many of its
// iterations a query may take (a count, never a wall time, so that a plan does not depend on the
// machine), the clearance kept beyond each body's bounding sphere, the transfers' speed and
// acceleration limits, the staging stand-off (none: docking.standoff_m) and the final approach's
// speed along the slot axis.
enum class Planner { RrtConnect, RrtStar };
struct PlanningSpec {
  Planner planner = Planner::RrtConnect;
  int iterations = 20000;
  double clearance_m = 0.15;
  double max_speed_m_s = 1.0;
  double max_acceleration_m_s2 = 1.0;
  std::optional<double> standoff_m;
  double approach_speed_m_s = 0.1;

  bool operator==(const PlanningSpec&) const = default;
};

// `scatter:` (self-assembly only, instead of `initial`): `count` modules drawn uniformly in a box
// from the run's seed (engine/random_stream.h, purpose Scatter), each at least min_separation_m
// from the others horizontally, with a uniform heading; resting on the ground, or at a drawn
// height in the box.
struct ScatterSpec {
  int count = 0;  // 0: 4^level
  std::array<double, 3> min_m = {-5.0, -5.0, 0.0};
  std::array<double, 3> max_m = {5.0, 5.0, 0.0};
  double min_separation_m = 1.0;
  bool on_ground = true;
  // `faulty: [{count, faults}]`: that many of the drawn modules (the first drawn, group after
  // group) carry those known faults.
  struct Faulty {
    int count = 1;
    std::vector<KnownFault> faults;
    bool operator==(const Faulty&) const = default;
  };
  std::vector<Faulty> faulty;

  bool operator==(const ScatterSpec&) const = default;
};

// The true plant where it differs from the model the controllers and allocators use
// (`uncertainty:`): fixed values, which a batch file draws. Per module (entry i for module i; a
// shorter list leaves the rest nominal), per rotor k = 1..4: the true thrust constant, reaction
// torque constant and motor time constant over the module's nominal ones. Module properties:
// they go with the module through every merge.
struct ModuleUncertainty {
  std::array<double, 4> thrust_factor = {1.0, 1.0, 1.0, 1.0};
  std::array<double, 4> torque_factor = {1.0, 1.0, 1.0, 1.0};
  std::array<double, 4> motor_time_constant_factor = {1.0, 1.0, 1.0, 1.0};

  bool operator==(const ModuleUncertainty&) const = default;
};
struct UncertaintySpec {
  std::vector<ModuleUncertainty> modules;

  bool operator==(const UncertaintySpec&) const = default;
};

// A steady wind (`wind:`): the air moves at `velocity_m_s` (world frame) everywhere, so each
// module's drag acts on its velocity relative to it.
struct WindSpec {
  std::array<double, 3> velocity_m_s = {0.0, 0.0, 0.0};

  bool operator==(const WindSpec&) const = default;
};

struct OutputsSpec {
  std::string dir = "out";  // used when the command line gives no --out
  // latch_loads.csv and the member forces in the replay (docs/structure.md): off by default, as
  // the truss solve per record step costs time at level 5.
  bool latch_loads = false;

  bool operator==(const OutputsSpec&) const = default;
};

struct Scenario {
  std::string source;  // the file it was loaded from ("" when built in code)
  std::string name;    // defaults to the file's stem
  std::string description;
  assembly::ModuleSpec module;
  AssemblySpec assembly;
  // Never empty once loaded (but with `scatter`, whose modules are drawn when it is planned): a
  // file without `initial` gets the whole assembly at rest at (0, 0, 1).
  std::vector<InitialBody> initial;
  std::vector<Payload> payloads;
  std::vector<FaultSpec> faults;  // in the order written; empty: no rotor fails
  ControllerSpec controller;
  DockingSpec docking;
  SimSpec sim;
  OutputsSpec outputs;
  PlanningSpec planning;  // read and written only with assembly.goal
  std::optional<ScatterSpec> scatter;  // with assembly.goal, instead of `initial`
  std::vector<Obstacle> obstacles;     // `obstacles:` static colliders of the field, in the order written
  UncertaintySpec uncertainty;         // `uncertainty:` the true plant's differences from the nominal model
  WindSpec wind;                       // `wind:` a steady wind

  bool operator==(const Scenario&) const = default;
};

}  // namespace ftasim::scenario
