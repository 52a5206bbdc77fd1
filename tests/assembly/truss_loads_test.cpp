// Tests of assembly/truss_loads: the parts' weights kept whole (resultant and moment) at the joints, the rotors' forces and couples, and the hovering cases balanced so that the supports carry nothing.
#include "assembly/truss_loads.h"

#include <random>

#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"
#include "assembly/gravity.h"
#include "assembly/truss_solve.h"

namespace ftasim::assembly {
namespace {

struct Resultant {
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();  // moment about the origin
};
Resultant resultant(const Truss& t, const std::vector<Eigen::Vector3d>& loads) {
  Resultant r;
  for (std::size_t j = 0; j < loads.size(); ++j) {
    r.force += loads[j];
    r.moment += t.joints_m[j].cross(loads[j]);
  }
  return r;
}

// The weight at the joints is the assembly's weight acting at its centre of mass (assembly/'s
// mass model, built from the same parts by another path), at every level.
TEST(TrussLoads, TheJointsCarryTheWholeWeightThroughTheCentreOfMass) {
  const ModuleSpec spec;
  for (int level = 0; level <= 3; ++level) {
    const Truss t = assembly_truss(spec.geometry.submodule_edge_m, level);
    const Resultant r = resultant(t, weight_joint_loads(spec, level, t));
    const AssemblyMass mass = assembly_mass(spec, level);
    const Eigen::Vector3d weight(0, 0, -mass.total.mass_kg * kGravity_m_s2);
    EXPECT_LT((r.force - weight).norm(), 1e-12 * weight.norm()) << "level " << level;
    EXPECT_LT((r.moment - mass.total.com_m.cross(weight)).norm(), 1e-12 * weight.norm()) << "level " << level;
  }
}

// A force split over a submodule keeps its resultant and its moment; a couple is a pure couple.
TEST(TrussLoads, SplitsKeepForceAndMomentAndACoupleIsPure) {
  const ModuleSpec spec;
  const Truss t = assembly_truss(spec.geometry.submodule_edge_m, 1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const int module = i % 4, sub = (i / 4) % 4;
    const Eigen::Vector3d point(u(rng), u(rng), u(rng)), force(10 * u(rng), 10 * u(rng), 10 * u(rng));
    std::vector<Eigen::Vector3d> loads(t.joints_m.size(), Eigen::Vector3d::Zero());
    add_submodule_force(t, 1, module, sub, point, force, loads);
    const Resultant r = resultant(t, loads);
    EXPECT_LT((r.force - force).norm(), 1e-12 * force.norm());
    EXPECT_LT((r.moment - point.cross(force)).norm(), 1e-12 * force.norm());
    std::vector<Eigen::Vector3d> couple(t.joints_m.size(), Eigen::Vector3d::Zero());
    add_submodule_couple(t, 1, module, sub, 0.37, couple);
    const Resultant c = resultant(t, couple);
    EXPECT_LT(c.force.norm(), 1e-12);
    EXPECT_LT((c.moment - Eigen::Vector3d(0, 0, 0.37)).norm(), 1e-12);
  }
}

// Hovering, the rotors balance the weight and the payload: the loads sum to nothing, force and
// moment, so the 3-2-1 supports carry nothing but rounding; at rest they carry the weight, each
// corner vertically. A 2-assembly's real rotors lift it with no payload, not with 30 kg.
TEST(TrussLoads, HoveringCasesNeedNoSupportAndRestStandsOnTheCorners) {
  const ModuleSpec spec;
  const int level = 2;
  const Truss t = assembly_truss(spec.geometry.submodule_edge_m, level);
  const TrussSolver solver(t, 1.9e6, base_supports(t, level), fractal_elimination_order(t, level));
  for (const TrussCase c : {TrussCase::Top, TrussCase::Corners})
    for (const double payload : {0.0, 10.0, 30.0}) {
      const TrussLoadCase lc = truss_load_case(spec, level, t, c, payload);
      const Resultant r = resultant(t, lc.joint_load_N);
      EXPECT_LT(r.force.norm(), 1e-9 * lc.weight_N);
      EXPECT_LT(r.moment.norm(), 1e-9 * lc.weight_N);
      double thrust = 0.0;
      for (const double x : lc.rotor_thrust_N) thrust += x;
      EXPECT_NEAR(thrust, lc.weight_N, 1e-9 * lc.weight_N);
      const TrussSolution s = solver.solve(lc.joint_load_N);
      double reaction = 0.0;
      for (const auto& x : s.support_reaction_N) reaction = std::max(reaction, x.norm());
      EXPECT_LT(reaction, 1e-8 * lc.weight_N) << "payload " << payload;
      EXPECT_EQ(lc.hover_feasible, payload < 20.0) << "payload " << payload;
    }
  const TrussLoadCase rest = truss_load_case(spec, level, t, TrussCase::Rest, 0.0);
  EXPECT_TRUE(rest.rotor_thrust_N.empty());
  const TrussSolution s = solver.solve(rest.joint_load_N);
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (const auto& x : s.support_reaction_N) total += x;
  EXPECT_LT((total - Eigen::Vector3d(0, 0, rest.weight_N)).norm(), 1e-9 * rest.weight_N);
  for (const int corner : bottom_corner_joints(t, level)) {
    const Eigen::Vector3d& x = s.support_reaction_N[static_cast<std::size_t>(corner)];
    EXPECT_GT(x.z(), 0.25 * rest.weight_N);
    EXPECT_LT(x.head<2>().norm(), 1e-9 * rest.weight_N);
  }
}

}  // namespace
}  // namespace ftasim::assembly
