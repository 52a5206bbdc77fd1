// Merging two latched bodies into one: compiled as one group body, posed on a, with the momenta of both.
#include "engine/merge.h"

#include <algorithm>
#include <iterator>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <fmt/core.h>

#include "assembly/module_geometry.h"

namespace ftasim::engine {

namespace {
// Deep enough that every int32 module id lies in one root group.
constexpr int kRootLevel = 16;

// Centre of the group (level, first_module) relative to the root group's centre. Module
// first_module is the group's module 0, which sits at module_centre_lattice(0, level) in it.
assembly::LatticePoint group_centre_in_root(int level, int first_module) {
  const assembly::LatticePoint in_root = assembly::module_centre_lattice(assembly::ModuleId{first_module}, kRootLevel);
  const assembly::LatticePoint in_group = assembly::module_centre_lattice(assembly::ModuleId{0}, level);
  assembly::LatticePoint d;
  for (int i = 0; i < 3; ++i) d.c[i] = in_root.c[i] - in_group.c[i];
  return d;
}

double unit_m(const scenario::Scenario& s) { return assembly::module_geometry(s.module).submodule_circumradius_m; }

// Where b's G is in a's G frame, metres, zero attitude.
Eigen::Vector3d offset_m(const scenario::Scenario& s, const BodyModel& from, const BodyModel& to) {
  return group_offset_lattice(from.level, from.first_module, to.level, to.first_module).position(unit_m(s));
}

Eigen::Matrix3d inertia_W(const Eigen::Matrix3d& inertia_B, const Eigen::Quaterniond& q_WB) {
  const Eigen::Matrix3d R = q_WB.toRotationMatrix();
  return R * inertia_B * R.transpose();
}

bool holds(const BodyModel& body, std::int32_t module) {
  return std::binary_search(body.modules.begin(), body.modules.end(), assembly::ModuleId{module});
}
}  // namespace

assembly::LatticePoint group_offset_lattice(int from_level, int from_first_module, int level, int first_module) {
  const assembly::LatticePoint from = group_centre_in_root(from_level, from_first_module);
  const assembly::LatticePoint to = group_centre_in_root(level, first_module);
  assembly::LatticePoint d;
  for (int i = 0; i < 3; ++i) d.c[i] = to.c[i] - from.c[i];
  return d;
}

Eigen::Vector3d linear_momentum_kgm_s(double mass_kg, const BodyState& s) { return mass_kg * s.velocity_W; }

Eigen::Vector3d angular_momentum_kgm2_s(double mass_kg, const Eigen::Matrix3d& inertia_B_kgm2, const BodyState& s) {
  return s.com_W.cross(mass_kg * s.velocity_W) + inertia_W(inertia_B_kgm2, s.q_WB) * s.omega_W;
}

BodyState slot_state(const scenario::Scenario& scenario, const BodyModel& a, const BodyState& state_a, const BodyModel& b) {
  BodyState s;
  s.q_WB = state_a.q_WB;
  // a's com -> a's G -> b's G -> b's com, all in a's axes.
  s.com_W = state_a.com_W + state_a.q_WB * (offset_m(scenario, a, b) + b.mass_G.com_m - a.mass_G.com_m);
  s.omega_W = state_a.omega_W;
  s.velocity_W = state_a.velocity_W + state_a.omega_W.cross(s.com_W - state_a.com_W);
  return s;
}

MergeResult merge_bodies(const scenario::Scenario& scenario, const BodyModel& a, const BodyState& state_a,
                         const BodyModel& b, const BodyState& state_b) {
  if (a.modules.empty() || b.modules.empty()) throw std::invalid_argument("merge_bodies: a body without modules");
  std::vector<assembly::ModuleId> modules;
  modules.reserve(a.modules.size() + b.modules.size());
  std::merge(a.modules.begin(), a.modules.end(), b.modules.begin(), b.modules.end(), std::back_inserter(modules));
  if (const auto twice = std::adjacent_find(modules.begin(), modules.end()); twice != modules.end())
    throw std::invalid_argument(fmt::format("merge_bodies: module {} is in both bodies", twice->value));
  // The smallest group holding both: ids agree above its level.
  int level = 0;
  while ((modules.front().value >> (2 * level)) != (modules.back().value >> (2 * level))) ++level;
  const int first = (modules.front().value >> (2 * level)) << (2 * level);

  MergeResult r;
  r.model = compile_group_body(scenario, level, first, modules);  // throws if the ports do not connect them
  const BodyModel& m = r.model;

  // Pose: a's attitude, and a's modules exactly where they are: a's G sits at its lattice offset
  // in the merged G.
  const Eigen::Quaterniond q_WB = state_a.q_WB.normalized();
  const Eigen::Vector3d a_G_in_merged = offset_m(scenario, m, a);
  r.state.q_WB = q_WB;
  r.state.com_W = state_a.com_W + q_WB * (m.mass_G.com_m - a_G_in_merged - a.mass_G.com_m);

  // The latch's correction of b: its G against its slot, its attitude against a's.
  const Eigen::Vector3d b_G_W = state_b.com_W - state_b.q_WB * b.mass_G.com_m;
  const Eigen::Vector3d slot_G_W = state_a.com_W + q_WB * (offset_m(scenario, a, b) - a.mass_G.com_m);
  r.correction_m = (b_G_W - slot_G_W).norm();
  r.correction_deg = state_b.q_WB.normalized().angularDistance(q_WB) * 180.0 / std::numbers::pi;

  // Velocities from the two rigid bodies' momenta. The rotors' spin angular momentum is not in
  // them: each rotor keeps its speed across the merge (the rotor bank carries it), so it is
  // conserved on its own and must not be added here a second time.
  r.linear_momentum_before_kgm_s = linear_momentum_kgm_s(a.mass_kg(), state_a) + linear_momentum_kgm_s(b.mass_kg(), state_b);
  r.angular_momentum_before_kgm2_s = angular_momentum_kgm2_s(a.mass_kg(), a.mass_G.inertia_kgm2, state_a) +
                                     angular_momentum_kgm2_s(b.mass_kg(), b.mass_G.inertia_kgm2, state_b);
  r.state.velocity_W = r.linear_momentum_before_kgm_s / m.mass_kg();
  const Eigen::Vector3d spin_L =
      r.angular_momentum_before_kgm2_s - r.state.com_W.cross(m.mass_kg() * r.state.velocity_W);  // about the new com
  r.state.omega_W = inertia_W(m.mass_G.inertia_kgm2, q_WB).ldlt().solve(spin_L);
  r.linear_momentum_after_kgm_s = linear_momentum_kgm_s(m.mass_kg(), r.state);
  r.angular_momentum_after_kgm2_s = angular_momentum_kgm2_s(m.mass_kg(), m.mass_G.inertia_kgm2, r.state);

  // The ports the latch closes: one module on each side.
  for (assembly::Port p : assembly::assembly_ports(level)) {
    const std::int32_t ma = first + p.module_a.value, mb = first + p.module_b.value;
    if (!((holds(a, ma) && holds(b, mb)) || (holds(b, ma) && holds(a, mb)))) continue;
    p.module_a = assembly::ModuleId{ma};
    p.module_b = assembly::ModuleId{mb};
    p.group = ma >> (2 * p.level);
    r.closed_ports.push_back(p);
  }
  return r;
}

}  // namespace ftasim::engine
