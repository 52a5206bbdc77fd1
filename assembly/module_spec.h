// ModuleSpec: every parameter of the elementary module (the Tetracopter), defaults from PHYSICS.md 1b.
#pragma once

#include <array>

namespace ftasim::assembly {

// Frame geometry of the Tetracopter: four tetrahedral submodules of edge `a` arranged
// by the generation rule, so the module's own tetrahedron has edge 2a.
struct GeometrySpec {
  double submodule_edge_m = 0.24455;  // a
  double rotor_radial_m = 0.1304;     // mu: central axis to each lower rotor axis, horizontal
  double rotor_plane_gap_m = 0.1688;  // h: lower rotor plane to upper rotor plane

  bool operator==(const GeometrySpec&) const = default;
};

// One rotor type for all four rotors; per-rotor values are indexed by k-1 (rotor k = 1..4).
struct RotorSpec {
  double radius_m = 0.0635;                    // 5-inch propeller
  double k_thrust_N_per_rad2s2 = 1.716e-6;     // free-air thrust = k_T w^2
  double k_drag_Nm_per_rad2s2 = 0.014 * 1.716e-6;  // reaction torque = k_D w^2
  double k_friction_Nm_s_per_rad = 2e-6;       // bearing friction torque = k_F w
  double inertia_kgm2 = 6e-6;                  // propeller plus motor bell, about the rotor axis
  double motor_time_constant_s = 0.03;         // first-order lag of the rotor speed
  double speed_min_rad_s = 100.0;              // armed idle
  double speed_max_rad_s = 2930.0;
  // Frame obstruction: fraction of free-air thrust kept (CFD of the paper): lower 0.38, top 0.56.
  std::array<double, 4> efficiency = {0.38, 0.38, 0.38, 0.56};
  // +1 counter-clockwise seen from above (angular velocity along +z): rotors 1 and 3 CCW.
  std::array<int, 4> spin = {+1, -1, +1, -1};

  bool operator==(const RotorSpec&) const = default;
};

// Body drag: force -k u|u| per body axis, torque -k p|p| per body axis.
struct DragSpec {
  std::array<double, 3> linear_N_per_m2s2 = {0.03, 0.03, 0.03};
  std::array<double, 3> angular_Nm_per_rad2s2 = {1e-4, 1e-4, 1e-4};

  bool operator==(const DragSpec&) const = default;
};

// The parts whose masses sum to the Tetracopter's 0.740 kg, placed as PHYSICS.md 1b says.
struct PartsSpec {
  double motor_kg = 0.032;        // each of 4, at the rotor
  double propeller_kg = 0.004;    // each of 4, at the rotor, a two-blade rod averaged over a turn
  double esc_kg = 0.008;          // each of 4, at the rotor
  double arm_mounts_kg = 0.088;   // total, split over the four rotor mounts
  double tube_kg = 0.0015;        // each of the 24 submodule edges, a thin rod
  double connectors_kg = 0.150;   // total, spread over the ten frame vertices
  double battery_kg = 0.220;      // solid box on the central plate
  std::array<double, 3> battery_size_m = {0.075, 0.035, 0.030};
  double electronics_kg = 0.040;  // flight controller and power board, on the central plate
  double wiring_kg = 0.030;       // on the central plate
  // Position of the central plate relative to the module's centroid (body frame).
  std::array<double, 3> plate_offset_m = {0.0, 0.0, 0.0};

  bool operator==(const PartsSpec&) const = default;
};

// Latch (docking) hardware: carried by every module of an assembly, split over its four vertices.
enum class LatchMode { Auto, On, Off };  // Auto: on in assemblies of level >= 1, off for a lone module
struct LatchSpec {
  double mass_kg = 0.035;
  LatchMode mode = LatchMode::Auto;

  bool operator==(const LatchSpec&) const = default;
};

// Carbon-fibre tube of the truss members (used by the structural model).
struct TubeSpec {
  double outer_diameter_m = 0.005;
  double inner_diameter_m = 0.003;
  double youngs_modulus_Pa = 150e9;

  bool operator==(const TubeSpec&) const = default;
};

struct ModuleSpec {
  GeometrySpec geometry;
  RotorSpec rotor;
  DragSpec drag;
  PartsSpec parts;
  LatchSpec latch;
  TubeSpec tube;

  bool operator==(const ModuleSpec&) const = default;
};

// Whether the latch hardware is on the modules of an assembly of this level.
inline bool latch_on(const LatchSpec& latch, int level) {
  if (latch.mode == LatchMode::Auto) return level >= 1;
  return latch.mode == LatchMode::On;
}

}  // namespace ftasim::assembly
