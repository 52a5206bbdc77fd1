// The assembly as a pin-jointed truss at the submodule level: topology, stiffness and determinacy.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "assembly/tetrahedron.h"

namespace ftasim::assembly {

// Members are the edges of the submodule tetrahedra, joints their distinct vertices (a vertex
// shared by two submodules is one joint). Positions relative to the assembly's geometric centre.
struct Truss {
  int tetrahedra = 0;
  std::vector<LatticePoint> joint_lattice;  // units of the submodule circumradius
  std::vector<Eigen::Vector3d> joints_m;
  std::vector<std::array<int, 2>> members;  // joint indices, first < second
};

Truss assembly_truss(double submodule_edge_m, int level);

// A support restraint: joint `joint` cannot move along `direction` (unit).
struct Support {
  int joint = 0;
  Eigen::Vector3d direction;
};

// The 3-2-1 support of the assembly standing on its three base corners: the first corner fixed,
// the second held across the base edge to it and vertically, the third vertically. Exactly six
// restraints that remove the rigid-body motions and no more.
std::vector<Support> base_supports(const Truss& truss, int level);

// Global stiffness matrix (3 dof per joint) of the truss with members of axial stiffness
// EA / L, each support a spring of stiffness `support_N_per_m` along its direction.
Eigen::SparseMatrix<double> stiffness_matrix(const Truss& truss, double axial_stiffness_N,
                                             const std::vector<Support>& supports, double support_N_per_m);

// Whether a symmetric positive semi-definite matrix has full rank: its sparse LDL^T
// factorisation has no pivot below `relative_tolerance` times the largest.
bool has_full_rank(const Eigen::SparseMatrix<double>& k, double relative_tolerance = 1e-9);

struct TopologyReport {
  int level = 0;
  int tetrahedra = 0;
  int members = 0;
  int joints = 0;
  bool statically_determinate = false;  // members + 6 == 3 joints and the supported stiffness is regular
};

// Topology and determinacy of the truss (any positive member stiffness gives the same rank).
TopologyReport truss_topology(const Truss& truss, int level);

}  // namespace ftasim::assembly
