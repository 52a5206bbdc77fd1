// Tests of assembly/body_truss: lumped masses against the module's mass properties, the flight solve against the static one, every module balanced by its latches under an arbitrary rigid motion, mechanisms refused.
#include "assembly/body_truss.h"

#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "assembly/gravity.h"
#include "assembly/module_geometry.h"
#include "assembly/module_parts.h"
#include "assembly/rotor_set.h"
#include "assembly/tube_section.h"

namespace ftasim::assembly {
namespace {

std::vector<ModuleId> all_modules(int level) {
  std::vector<ModuleId> m(static_cast<std::size_t>(modules_in_level(level)));
  for (std::size_t i = 0; i < m.size(); ++i) m[i] = ModuleId{static_cast<std::int32_t>(i)};
  return m;
}

// Each module of the group in its slot, payloads at their vertices: com relative to the group's
// centre, inertia about the module's own com (as the engine's body model has them).
std::vector<MassProperties> module_masses(const ModuleSpec& spec, int level, bool latch, std::span<const VertexMass> payloads) {
  const ModuleGeometry g = module_geometry(spec);
  const MassProperties one = module_mass_properties(spec, latch);
  std::vector<MassProperties> out;
  for (const ModuleId m : all_modules(level)) {
    const Eigen::Vector3d centre = module_centre_lattice(m, level).position(g.submodule_circumradius_m);
    std::vector<MassProperties> own{translated(one, centre)};
    for (const VertexMass& p : payloads)
      if (p.module.value == m.value) own.push_back(point_mass(p.mass_kg, module_vertex_lattice(m, level, p.vertex).position(g.submodule_circumradius_m)));
    out.push_back(combine(own));
  }
  return out;
}

TEST(BodyTruss, LumpedJointMassesHaveTheModulesMassAndFirstMoment) {
  ModuleSpec spec;
  for (const auto offset : {std::array<double, 3>{0.0, 0.0, 0.0}, std::array<double, 3>{0.004, -0.003, 0.006}}) {
    spec.parts.plate_offset_m = offset;
    const std::vector<VertexMass> payload{{ModuleId{3}, 3, 0.7}};
    const std::vector<MassProperties> mass = module_masses(spec, 1, true, payload);
    const BodyTruss body(spec, 1, all_modules(1), true, payload, mass);
    for (std::size_t i = 0; i < 4; ++i) {
      double kg = 0.0;
      Eigen::Vector3d first = Eigen::Vector3d::Zero();
      for (const JointMass& j : body.joint_masses(i)) {
        EXPECT_GT(j.mass_kg, 0.0);
        kg += j.mass_kg;
        first += j.mass_kg * body.truss().joints_m[static_cast<std::size_t>(body.module_joints(i)[static_cast<std::size_t>(j.joint)])];
      }
      EXPECT_EQ(body.joint_masses(i).size(), 10u);
      EXPECT_NEAR(kg, mass[i].mass_kg, 1e-12) << "module " << i;
      EXPECT_LT((first / kg - mass[i].com_m).norm(), 1e-12) << "module " << i;
    }
  }
}

// Rotor loads in body order (module m, rotors 1..4), couples about the vertical -s k_D F.
struct HoverLoads {
  std::vector<Eigen::Vector3d> rotor_force, rotor_couple, module_force, module_couple;
  BodyExternalLoads view() const { return {rotor_force, rotor_couple, module_force, module_couple}; }
};

TEST(BodyTruss, AStillBodyCarriesWhatTheStaticTopCaseCarries) {
  const ModuleSpec spec;
  const int level = 2;
  const TrussLoadCase top = truss_load_case(spec, level, assembly_truss(spec.geometry.submodule_edge_m, level), TrussCase::Top, 0.0);
  const Truss t = assembly_truss(spec.geometry.submodule_edge_m, level);
  const TrussSolution reference = TrussSolver(t, tube_section(spec.tube).axial_stiffness_N, base_supports(t, level),
                                              fractal_elimination_order(t, level)).solve(top.joint_load_N);
  const std::vector<MassProperties> mass = module_masses(spec, level, true, {});
  const BodyTruss body(spec, level, all_modules(level), true, {}, mass);
  const std::vector<Rotor> rotors = assembly_rotors(spec, level);
  HoverLoads in;
  for (std::size_t j = 0; j < rotors.size(); ++j) {
    const double thrust = top.rotor_thrust_N[j];
    in.rotor_force.push_back(thrust * rotors[j].axis);
    const double f = thrust / (rotors[j].efficiency * spec.rotor.k_thrust_N_per_rad2s2);
    in.rotor_couple.push_back(Eigen::Vector3d(0, 0, -rotors[j].spin * spec.rotor.k_drag_Nm_per_rad2s2 * f));
  }
  in.module_force.assign(16, Eigen::Vector3d::Zero());
  in.module_couple.assign(16, Eigen::Vector3d::Zero());
  BodyMotion still;
  still.com_m = combine(mass).com_m;
  still.gravity_m_s2 = Eigen::Vector3d(0, 0, -kGravity_m_s2);
  BodyTrussResult out;
  body.solve(still, in.view(), out);
  ASSERT_EQ(out.axial_force_N.size(), reference.axial_force_N.size());
  double largest = 0.0;
  for (const double f : reference.axial_force_N) largest = std::max(largest, std::abs(f));
  for (std::size_t k = 0; k < out.axial_force_N.size(); ++k) EXPECT_NEAR(out.axial_force_N[k], reference.axial_force_N[k], 1e-9 * largest) << k;
  EXPECT_LT(out.residual_N, 1e-9 * top.weight_N);
  // The ports as port_loads gives them, plus module_b's own load at the joint.
  const std::vector<PortLoad> ports = port_loads(t, reference, level);
  ASSERT_EQ(out.ports.size(), ports.size());
  for (std::size_t p = 0; p < ports.size(); ++p) {
    const std::size_t b = static_cast<std::size_t>(ports[p].port.module_b.value);
    const auto& joints = body.module_joints(b);
    const auto slot = static_cast<std::size_t>(std::find(joints.begin(), joints.end(), ports[p].joint) - joints.begin());
    const Eigen::Vector3d own_b = body.last_module_loads(b)[slot];
    EXPECT_EQ(out.ports[p].joint, ports[p].joint);
    EXPECT_LT((out.ports[p].force_N - (ports[p].force_N + own_b)).norm(), 1e-9 * largest) << p;
    EXPECT_NEAR(out.ports[p].axial_max_N, ports[p].axial_max_N, 1e-9 * largest);
  }
}

// Any rigid motion whose accelerations balance the loads (Newton and Euler for the whole body):
// every module, cut free at its latches, is moved by its own loads and its latches' forces as its
// mass and inertia say, and the truss's supports carry nothing.
TEST(BodyTruss, UnderAnyRigidMotionEveryModuleIsMovedByItsOwnLoadsAndItsLatches) {
  ModuleSpec spec;
  spec.parts.plate_offset_m = {0.003, 0.002, -0.004};
  const int level = 2;
  const std::vector<VertexMass> payload{{ModuleId{15}, 3, 2.0}, {ModuleId{0}, 0, 0.4}};
  const std::vector<MassProperties> mass = module_masses(spec, level, true, payload);
  const BodyTruss body(spec, level, all_modules(level), true, payload, mass);
  const std::vector<Rotor> rotors = assembly_rotors(spec, level);
  std::mt19937_64 draw(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto vec = [&](double s) { return Eigen::Vector3d(s * u(draw), s * u(draw), s * u(draw)); };
  for (int trial = 0; trial < 5; ++trial) {
    HoverLoads in;
    for (std::size_t j = 0; j < rotors.size(); ++j) {
      in.rotor_force.push_back((3.0 + u(draw)) * rotors[j].axis);
      in.rotor_couple.push_back(vec(0.05));
    }
    for (int i = 0; i < 16; ++i) {
      in.module_force.push_back(vec(0.3));
      in.module_couple.push_back(vec(0.01));
    }
    const MassProperties whole = combine(mass);
    BodyMotion m;
    m.com_m = whole.com_m;
    m.gravity_m_s2 = Eigen::Quaterniond::UnitRandom().toRotationMatrix() * Eigen::Vector3d(0, 0, -kGravity_m_s2);
    m.omega_rad_s = vec(2.0);
    // Newton and Euler: the accelerations the loads give.
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < rotors.size(); ++j) {
      force += in.rotor_force[j];
      torque += (rotors[j].pos_m - whole.com_m).cross(in.rotor_force[j]) + in.rotor_couple[j];
    }
    const ModuleGeometry g = module_geometry(spec);
    for (int i = 0; i < 16; ++i) {
      const Eigen::Vector3d centre = module_centre_lattice(ModuleId{i}, level).position(g.submodule_circumradius_m);
      force += in.module_force[static_cast<std::size_t>(i)];
      torque += (centre - whole.com_m).cross(in.module_force[static_cast<std::size_t>(i)]) + in.module_couple[static_cast<std::size_t>(i)];
    }
    m.accel_m_s2 = force / whole.mass_kg + m.gravity_m_s2;
    m.alpha_rad_s2 = whole.inertia_kgm2.inverse() * (torque - m.omega_rad_s.cross(whole.inertia_kgm2 * m.omega_rad_s));
    BodyTrussResult out;
    body.solve(m, in.view(), out);
    const double scale = whole.mass_kg * kGravity_m_s2;
    EXPECT_LT(out.residual_N, 1e-9 * scale) << "trial " << trial;
    for (int i = 0; i < 16; ++i) {
      const auto si = static_cast<std::size_t>(i);
      const Eigen::Vector3d r = mass[si].com_m - whole.com_m;
      const Eigen::Vector3d a_i = m.accel_m_s2 + m.alpha_rad_s2.cross(r) + m.omega_rad_s.cross(m.omega_rad_s.cross(r));
      Eigen::Vector3d own = mass[si].mass_kg * m.gravity_m_s2 + in.module_force[si];
      for (int k = 0; k < 4; ++k) own += in.rotor_force[4 * si + static_cast<std::size_t>(k)];
      Eigen::Vector3d latches = Eigen::Vector3d::Zero();
      for (const PortLoad& p : out.ports) {
        if (p.port.module_a.value == i) latches += p.force_N;
        if (p.port.module_b.value == i) latches -= p.force_N;
      }
      EXPECT_LT((own + latches - mass[si].mass_kg * a_i).norm(), 1e-9 * scale) << "trial " << trial << " module " << i;
    }
  }
}

TEST(BodyTruss, APartialGroupIsAMechanismAndSaysSo) {
  const ModuleSpec spec;
  const std::vector<ModuleId> three{ModuleId{0}, ModuleId{1}, ModuleId{2}};
  std::vector<MassProperties> mass = module_masses(spec, 1, true, {});
  mass.pop_back();
  try {
    const BodyTruss body(spec, 1, three, true, {}, mass);
    FAIL() << "three modules of a 1-assembly were taken for a rigid truss";
  } catch (const TrussError& e) {
    EXPECT_NE(std::string(e.what()).find("3 of its group's 4 modules is a mechanism"), std::string::npos) << e.what();
  }
}

TEST(BodyTruss, LoadsOfTheWrongSizeAreRefused) {
  const ModuleSpec spec;
  const BodyTruss body(spec, 1, all_modules(1), true, {}, module_masses(spec, 1, true, {}));
  const std::vector<Eigen::Vector3d> three(3, Eigen::Vector3d::Zero()), sixteen(16, Eigen::Vector3d::Zero()), four(4, Eigen::Vector3d::Zero());
  BodyTrussResult out;
  EXPECT_THROW(body.solve(BodyMotion{}, BodyExternalLoads{sixteen, sixteen, three, four}, out), std::invalid_argument);
}

}  // namespace
}  // namespace ftasim::assembly
