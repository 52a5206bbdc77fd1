// The docking ports' loads in a solved truss: each module's members' pull on the shared joint.
#include "assembly/port_loads.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

namespace ftasim::assembly {

Eigen::Vector3d module_pull_on_joint(const Truss& truss, const TrussSolution& solution, int module, int joint) {
  if (truss.member_module.size() != truss.members.size())
    throw std::invalid_argument("the truss does not say which module each member belongs to");
  Eigen::Vector3d pull = Eigen::Vector3d::Zero();
  for (std::size_t m = 0; m < truss.members.size(); ++m) {
    if (truss.member_module[m] != module) continue;
    const auto [a, b] = truss.members[m];
    if (a != joint && b != joint) continue;
    const int far = a == joint ? b : a;
    pull += solution.axial_force_N[m] *
            (truss.joints_m[static_cast<std::size_t>(far)] - truss.joints_m[static_cast<std::size_t>(joint)]).normalized();
  }
  return pull;
}

std::vector<PortLoad> port_loads(const Truss& truss, const TrussSolution& solution, int level) {
  std::unordered_map<LatticePoint, int, LatticePointHash> joint_of;
  for (std::size_t i = 0; i < truss.joint_lattice.size(); ++i) joint_of.emplace(truss.joint_lattice[i], static_cast<int>(i));
  std::unordered_map<int, double> largest;  // |axial| per module
  for (std::size_t m = 0; m < truss.members.size(); ++m) {
    double& x = largest[truss.member_module[m]];
    x = std::max(x, std::abs(solution.axial_force_N[m]));
  }
  std::vector<PortLoad> out;
  for (const Port& p : assembly_ports(level)) {
    const auto a = largest.find(p.module_a.value), b = largest.find(p.module_b.value);
    const auto j = joint_of.find(p.point);
    if (a == largest.end() || b == largest.end() || j == joint_of.end()) continue;
    PortLoad l;
    l.port = p;
    l.joint = j->second;
    l.force_N = module_pull_on_joint(truss, solution, p.module_b.value, l.joint);
    l.axial_max_N = std::max(a->second, b->second);
    out.push_back(l);
  }
  return out;
}

}  // namespace ftasim::assembly
