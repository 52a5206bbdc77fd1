// What each docking port (latch) carries in a solved truss: the force one module's side passes to the other's at their shared joint.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "assembly/fractal.h"
#include "assembly/truss.h"
#include "assembly/truss_solve.h"

namespace ftasim::assembly {

// The pull of module `module`'s members on joint `joint`: the sum over its members meeting there
// of their axial force along the member away from the joint (tension pulls the joint along it).
Eigen::Vector3d module_pull_on_joint(const Truss& truss, const TrussSolution& solution, int module, int joint);

struct PortLoad {
  Port port;
  int joint = -1;                          // the port's joint in the truss
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();  // module_b's side on module_a's at the joint: module_b's members' pull on it
  double axial_max_N = 0.0;                // the largest |axial force| over the two modules' members
};

// Every port of the level-`level` assembly whose two modules are both in the truss
// (module_set_truss or assembly_truss at that level; member_module filled), in port order.
std::vector<PortLoad> port_loads(const Truss& truss, const TrussSolution& solution, int level);

}  // namespace ftasim::assembly
