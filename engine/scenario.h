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

struct AssemblySpec {
  int level = 0;  // the target assembly: 4^level modules
  Representation representation = Representation::Collapsed;

  bool operator==(const AssemblySpec&) const = default;
};

// Where a body is told to go: one entry of its scripted reference, held from t_s until the next.
struct Waypoint {
  double t_s = 0.0;
  std::array<double, 3> position_m = {0.0, 0.0, 0.0};  // geometric centre (position guidance; its z also in attitude guidance)
  double yaw_deg = 0.0;                                // heading (position guidance)
  std::array<double, 3> rpy_deg = {0.0, 0.0, 0.0};     // attitude (attitude guidance)

  bool operator==(const Waypoint&) const = default;
};

// Position: track waypoints' position and yaw. Attitude: track their roll, pitch and yaw while
// holding the waypoint's altitude (for attitude-step responses).
enum class Guidance { Position, Attitude };

// One body at the start: an assembled `level`-assembly made of modules
// first_module .. first_module + 4^level - 1 (first_module a multiple of 4^level),
// or a free module when level is 0.
struct InitialBody {
  int level = 0;
  int first_module = 0;
  std::array<double, 3> position_m = {0.0, 0.0, 0.0};  // geometric centre of the body, world frame
  std::array<double, 3> rpy_deg = {0.0, 0.0, 0.0};     // roll, pitch, yaw (Z-Y-X)
  std::array<double, 3> velocity_m_s = {0.0, 0.0, 0.0};         // world frame
  std::array<double, 3> angular_velocity_rad_s = {0.0, 0.0, 0.0};  // body frame
  Guidance guidance = Guidance::Position;
  // Empty once loaded only if the file gave none: then the body holds its starting position and yaw.
  std::vector<Waypoint> waypoints;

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

  bool operator==(const SimSpec&) const = default;
};

struct OutputsSpec {
  std::string dir = "out";  // used when the command line gives no --out

  bool operator==(const OutputsSpec&) const = default;
};

struct Scenario {
  std::string source;  // the file it was loaded from ("" when built in code)
  std::string name;    // defaults to the file's stem
  std::string description;
  assembly::ModuleSpec module;
  AssemblySpec assembly;
  // Never empty once loaded: a file without `initial` gets the whole assembly at rest at (0, 0, 1).
  std::vector<InitialBody> initial;
  std::vector<Payload> payloads;
  ControllerSpec controller;
  SimSpec sim;
  OutputsSpec outputs;

  bool operator==(const Scenario&) const = default;
};

}  // namespace ftasim::scenario
