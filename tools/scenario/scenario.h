// Scenario: the plain, editable description of one run, as loaded from a scenario file with defaults filled in.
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

struct SimSpec {
  double duration_s = 10.0;
  double physics_rate_hz = 1000.0;
  double control_rate_hz = 500.0;  // physics rate is an integer multiple of it
  double record_rate_hz = 50.0;    // physics rate is an integer multiple of it
  std::uint64_t seed = 1;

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
  SimSpec sim;
  OutputsSpec outputs;

  bool operator==(const Scenario&) const = default;
};

}  // namespace ftasim::scenario
