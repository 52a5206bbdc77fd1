// The regular tetrahedron of the project's convention: unit vertex directions p_1..p_4 and an exact integer lattice.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace ftasim::assembly {

// Centre-to-vertex distance of a regular tetrahedron of edge `edge_m`: 0.5 sqrt(3/2) edge.
double circumradius_m(double edge_m);

// p_i for i = 0..3 (PHYSICS.md's p_1..p_4): base horizontal, apex up (p_4 = +z),
// p_1 at azimuth 0 in the x-z plane, p_2 at +120 deg, p_3 at +240 deg.
const std::array<Eigen::Vector3d, 4>& vertex_directions();

// Points of the fractal are integer combinations of p_1..p_4 (times a length). Since
// p_1 + p_2 + p_3 + p_4 = 0, a point is three integers c with position
// c0 p_1 + c1 p_2 + c2 p_3. Vertices shared by two bodies then compare exactly, with no
// floating-point merge tolerance.
struct LatticePoint {
  std::int64_t c[3] = {0, 0, 0};
  friend bool operator==(const LatticePoint&, const LatticePoint&) = default;
  LatticePoint& add(int direction, std::int64_t times);  // += times * p_{direction+1}
  Eigen::Vector3d position(double unit_m) const;
};

struct LatticePointHash {
  std::size_t operator()(const LatticePoint& p) const;
};

}  // namespace ftasim::assembly
