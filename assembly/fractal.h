// The generation rule: where every module, submodule and docking port of an n-assembly sits.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "assembly/ids.h"
#include "assembly/tetrahedron.h"

namespace ftasim::assembly {

// Lattice coordinates below are in units of the submodule circumradius r_a (a module's
// circumradius is 2 r_a; an n-assembly's is 2^(n+1) r_a), relative to the assembly's
// geometric centre (the centroid of its big tetrahedron).

// Centre of module m of an n-assembly: sum over l of 2^(l+1) p_{d_l}.
LatticePoint module_centre_lattice(ModuleId m, int level);

// The centre of the level-`level` group that holds module `first_module` (the module ids of one
// group are consecutive: the base-4 digits above `level` name it), relative to the centre of
// the level-`target_level` assembly: module_centre_lattice at level 0, the assembly's centre
// (the origin) at target_level. The planner and the docking rule both place groups by it.
LatticePoint group_centre_lattice(int level, int first_module, int target_level);

// Centre of submodule s (0..3) of module m, and vertex j (0..3) of that submodule.
LatticePoint submodule_centre_lattice(ModuleId m, int level, int s);

// Vertex j (0..3, direction p_{j+1}) of module m's own tetrahedron.
LatticePoint module_vertex_lattice(ModuleId m, int level, int j);

// A docking port: the vertex shared by two neighbouring sub-assemblies of one group.
struct Port {
  int level = 0;        // the group is a `level`-assembly made of four (level-1)-assemblies
  int group = 0;        // which group of that level (the module-id digits above `level`)
  int sub_a = 0;        // the two sub-assemblies it joins (0..3, sub_a < sub_b)
  int sub_b = 0;
  ModuleId module_a;    // the module of sub_a that holds the port (its corner towards sub_b)
  ModuleId module_b;
  int vertex_a = 0;     // which vertex of module_a it is (= sub_b), and of module_b (= sub_a)
  int vertex_b = 0;
  LatticePoint point;   // position, lattice units of r_a
};

// Every port of an n-assembly, by level (1..n), then group, then pair (a, b) in order:
// 6 per group, 2 (4^n - 1) in all.
std::vector<Port> assembly_ports(int level);

}  // namespace ftasim::assembly
