// The assembly as a pin-jointed truss at the submodule level: topology, stiffness and determinacy.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "assembly/ids.h"
#include "assembly/tetrahedron.h"

namespace ftasim::assembly {

// Members are the edges of the submodule tetrahedra, joints their distinct vertices (a vertex
// shared by two submodules is one joint). Positions relative to the assembly's geometric centre.
struct Truss {
  int tetrahedra = 0;
  std::vector<LatticePoint> joint_lattice;  // units of the submodule circumradius
  std::vector<Eigen::Vector3d> joints_m;
  std::vector<std::array<int, 2>> members;  // joint indices, first < second
  std::vector<int> member_module;            // the module (id in the level's assembly) each member belongs to
};

Truss assembly_truss(double submodule_edge_m, int level);
// The truss of some of a level-`level` assembly's modules only (a body holding part of it), at
// their places in the assembly: their submodules' edges and vertices, numbered as the modules
// are listed.
Truss module_set_truss(double submodule_edge_m, int level, std::span<const ModuleId> modules);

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
// factorisation has no pivot below `relative_tolerance` times the largest. It eliminates in AMD
// order, or in the matrix's own order (for a truss already numbered well, see below).
enum class Elimination { Amd, AsNumbered };
bool has_full_rank(const Eigen::SparseMatrix<double>& k, Elimination order = Elimination::Amd,
                   double relative_tolerance = 1e-9);

// Nested dissection along the fractal: the joints inside each group before the ports that join
// its four sub-assemblies, groups in post-order, the assembly's four corners last. Eliminating in
// this order only ever couples a group's few boundary joints, so the factor stays as sparse as
// the truss. Returns order[i] = the joint to number i-th.
std::vector<int> fractal_elimination_order(const Truss& truss, int level);

// The same truss with joint order[i] renumbered i.
Truss renumbered(const Truss& truss, const std::vector<int>& order);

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
