// Tests of assembly/port_loads and module_set_truss: every module's free body balanced by its ports' pulls, each port joint in equilibrium between its two modules, a body's partial truss.
#include "assembly/port_loads.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "assembly/truss_loads.h"

namespace ftasim::assembly {
namespace {

// Module m cut free at its ports: the loads and reactions on the joints only it has, less its
// members' pull on each joint it shares (the joint pushes back on them), sum to zero in force
// and in moment.
void expect_free_bodies_balanced(const Truss& t, const TrussSolution& s, const std::vector<Eigen::Vector3d>& load, int modules,
                                 double scale) {
  std::vector<int> owners(t.joints_m.size(), 0);
  std::vector<std::vector<int>> joints_of(static_cast<std::size_t>(modules));
  for (std::size_t k = 0; k < t.members.size(); ++k)
    for (const int j : t.members[k]) {
      auto& list = joints_of[static_cast<std::size_t>(t.member_module[k])];
      if (std::find(list.begin(), list.end(), j) == list.end()) {
        list.push_back(j);
        ++owners[static_cast<std::size_t>(j)];
      }
    }
  for (int m = 0; m < modules; ++m) {
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
    for (const int j : joints_of[static_cast<std::size_t>(m)]) {
      const Eigen::Vector3d f = owners[static_cast<std::size_t>(j)] == 1
                                    ? Eigen::Vector3d(load[static_cast<std::size_t>(j)] + s.support_reaction_N[static_cast<std::size_t>(j)])
                                    : Eigen::Vector3d(-module_pull_on_joint(t, s, m, j));
      force += f;
      moment += t.joints_m[static_cast<std::size_t>(j)].cross(f);
    }
    EXPECT_LT(force.norm(), 1e-9 * scale) << "module " << m;
    EXPECT_LT(moment.norm(), 1e-9 * scale) << "module " << m;
  }
}

TEST(PortLoads, EveryModuleIsBalancedByItsPortsAndEveryPortJointBetweenItsTwo) {
  const ModuleSpec spec;
  for (const auto& [level, which, payload] : {std::tuple{1, TrussCase::Rest, 0.0}, std::tuple{2, TrussCase::Top, 12.0}}) {
    const Truss t = assembly_truss(spec.geometry.submodule_edge_m, level);
    const TrussLoadCase lc = truss_load_case(spec, level, t, which, payload);
    const TrussSolution s = TrussSolver(t, 1.9e6, base_supports(t, level), fractal_elimination_order(t, level)).solve(lc.joint_load_N);
    expect_free_bodies_balanced(t, s, lc.joint_load_N, static_cast<int>(modules_in_level(level)), lc.weight_N);
    const std::vector<PortLoad> ports = port_loads(t, s, level);
    EXPECT_EQ(ports.size(), assembly_ports(level).size());
    for (const PortLoad& p : ports) {
      const Eigen::Vector3d other = module_pull_on_joint(t, s, p.port.module_a.value, p.joint);
      const std::size_t j = static_cast<std::size_t>(p.joint);
      EXPECT_LT((p.force_N + other + lc.joint_load_N[j] + s.support_reaction_N[j]).norm(), 1e-9 * lc.weight_N);
      EXPECT_GE(p.axial_max_N, std::max(p.force_N.norm(), other.norm()) / 6.0);  // a pull is at most six members'
    }
  }
}

// A body of two modules of a 1-assembly: their twenty vertices less the one port they share,
// their 48 members, each with its module.
TEST(PortLoads, APartialTrussHoldsItsModulesOnly) {
  const std::vector<ModuleId> two = {ModuleId{0}, ModuleId{2}};
  const Truss t = module_set_truss(0.24455, 1, two);
  EXPECT_EQ(t.joints_m.size(), 19u);
  EXPECT_EQ(t.members.size(), 48u);
  ASSERT_EQ(t.member_module.size(), 48u);
  EXPECT_EQ(std::count(t.member_module.begin(), t.member_module.end(), 2), 24);
  // The same joints where the whole assembly has them.
  const Truss whole = assembly_truss(0.24455, 1);
  for (const auto& v : t.joint_lattice) EXPECT_NE(std::find(whole.joint_lattice.begin(), whole.joint_lattice.end(), v), whole.joint_lattice.end());
  const TrussSolution none{std::vector<double>(48, 1.0), {}, {}};
  EXPECT_EQ(port_loads(t, none, 1).size(), 1u);  // the one port of modules 0 and 2
}

}  // namespace
}  // namespace ftasim::assembly
