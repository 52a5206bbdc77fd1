// Typed, stable ids of modules and rotors, and the flat rotor index 4*m + (k - 1).
#pragma once

#include <cstdint>

namespace ftasim::assembly {

// Module m of an n-assembly has base-4 digits d_{n-1} ... d_0; digit d_l says which of the four
// sub-assemblies (0..3 for p_1..p_4) holds it at level l+1, the top level most significant.
struct ModuleId {
  std::int32_t value = 0;
  friend auto operator<=>(const ModuleId&, const ModuleId&) = default;
};

// Rotor k (1..4) of a module: 1..3 in the bottom submodules (directions p_1..p_3), 4 on top.
struct RotorId {
  std::int32_t value = 0;  // the flat index 4*m + (k - 1)
  static constexpr RotorId of(ModuleId m, int k) { return RotorId{4 * m.value + (k - 1)}; }
  constexpr ModuleId module() const { return ModuleId{value / 4}; }
  constexpr int k() const { return value % 4 + 1; }
  friend auto operator<=>(const RotorId&, const RotorId&) = default;
};

// Number of modules of an n-assembly.
constexpr std::int64_t modules_in_level(int level) { return std::int64_t{1} << (2 * level); }

// Digit d_l of a module id (which sub-assembly at level l+1).
constexpr int module_digit(ModuleId m, int l) { return (m.value >> (2 * l)) & 3; }

}  // namespace ftasim::assembly
