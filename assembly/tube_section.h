// A truss member's tube as a section: area, second moment, axial stiffness, Euler buckling load.
#pragma once

#include <numbers>

#include "assembly/module_spec.h"

namespace ftasim::assembly {

struct TubeSection {
  double area_m2 = 0.0;                 // pi (D^2 - d^2) / 4
  double second_moment_m4 = 0.0;        // pi (D^4 - d^4) / 64
  double axial_stiffness_N = 0.0;       // E A
  double bending_stiffness_Nm2 = 0.0;   // E I
};

inline TubeSection tube_section(const TubeSpec& tube) {
  const double d_o = tube.outer_diameter_m, d_i = tube.inner_diameter_m;
  TubeSection s;
  s.area_m2 = std::numbers::pi * (d_o * d_o - d_i * d_i) / 4.0;
  s.second_moment_m4 = std::numbers::pi * (d_o * d_o * d_o * d_o - d_i * d_i * d_i * d_i) / 64.0;
  s.axial_stiffness_N = tube.youngs_modulus_Pa * s.area_m2;
  s.bending_stiffness_Nm2 = tube.youngs_modulus_Pa * s.second_moment_m4;
  return s;
}

// Euler's critical load of a pin-ended strut of length L and effective length factor K:
// pi^2 E I / (K L)^2 (K = 1 for pinned ends; PHYSICS.md 1b: the paper quotes K = 2).
inline double euler_buckling_load_N(const TubeSection& s, double length_m, double k) {
  const double effective_m = k * length_m;
  return std::numbers::pi * std::numbers::pi * s.bending_stiffness_Nm2 / (effective_m * effective_m);
}

}  // namespace ftasim::assembly
