// The regular tetrahedron of the project's convention and its integer lattice.
#include "assembly/tetrahedron.h"

#include <cmath>
#include <numbers>

namespace ftasim::assembly {

double circumradius_m(double edge_m) { return 0.5 * std::sqrt(1.5) * edge_m; }

const std::array<Eigen::Vector3d, 4>& vertex_directions() {
  static const std::array<Eigen::Vector3d, 4> p = [] {
    // Bottom vertices sit 1/3 below the centre (unit circumradius), sqrt(8/9) out.
    const double horizontal = std::sqrt(8.0 / 9.0);
    std::array<Eigen::Vector3d, 4> d;
    for (int i = 0; i < 3; ++i) {
      const double azimuth = 2.0 * std::numbers::pi * i / 3.0;
      d[i] = Eigen::Vector3d(horizontal * std::cos(azimuth), horizontal * std::sin(azimuth), -1.0 / 3.0);
    }
    d[3] = Eigen::Vector3d::UnitZ();
    return d;
  }();
  return p;
}

LatticePoint& LatticePoint::add(int direction, std::int64_t times) {
  if (direction < 3) {
    c[direction] += times;
  } else {  // p_4 = -(p_1 + p_2 + p_3)
    for (auto& ci : c) ci -= times;
  }
  return *this;
}

Eigen::Vector3d LatticePoint::position(double unit_m) const {
  const auto& p = vertex_directions();
  return unit_m * (static_cast<double>(c[0]) * p[0] + static_cast<double>(c[1]) * p[1] +
                   static_cast<double>(c[2]) * p[2]);
}

std::size_t LatticePointHash::operator()(const LatticePoint& p) const {
  // Large odd multipliers mix the three coordinates; collisions only cost a compare.
  const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v); };
  return static_cast<std::size_t>(u(p.c[0]) * 0x9E3779B97F4A7C15ull ^ u(p.c[1]) * 0xC2B2AE3D27D4EB4Full ^
                                  u(p.c[2]) * 0x165667B19E3779F9ull);
}

}  // namespace ftasim::assembly
