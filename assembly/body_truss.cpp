// A flying body's truss: the load maps built once (joint masses, rotor splits, couples, ports), then per solve only the right-hand side and the member forces.
#include "assembly/body_truss.h"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Dense>
#include <fmt/core.h>

#include "assembly/module_geometry.h"
#include "assembly/tube_section.h"

namespace ftasim::assembly {

namespace {

// Three joints that hold the truss still and no more (3-2-1): the first fixed, the second held
// across the line to it, the third out of their plane. A complete group stands on its base
// corners (base_supports); another set is picked from its extent.
std::vector<Support> rigid_body_supports(const Truss& t, int level, bool complete) {
  if (complete) return base_supports(t, level);
  const Eigen::Vector3d& x0 = t.joints_m[0];
  std::size_t j1 = 0, j2 = 0;
  for (std::size_t j = 1; j < t.joints_m.size(); ++j)
    if ((t.joints_m[j] - x0).squaredNorm() > (t.joints_m[j1] - x0).squaredNorm()) j1 = j;
  const Eigen::Vector3d e = (t.joints_m[j1] - x0).normalized();
  for (std::size_t j = 1; j < t.joints_m.size(); ++j)
    if (e.cross(t.joints_m[j] - x0).squaredNorm() > e.cross(t.joints_m[j2] - x0).squaredNorm()) j2 = j;
  const Eigen::Vector3d n = e.cross(t.joints_m[j2] - x0).normalized();
  return {{0, Eigen::Vector3d::UnitX()},        {0, Eigen::Vector3d::UnitY()}, {0, Eigen::Vector3d::UnitZ()},
          {static_cast<int>(j1), n},            {static_cast<int>(j1), n.cross(e)},
          {static_cast<int>(j2), n}};
}

TrussSolver make_solver(const ModuleSpec& spec, int level, std::span<const ModuleId> modules) {
  const Truss t = module_set_truss(spec.geometry.submodule_edge_m, level, modules);
  const bool complete = modules.size() == static_cast<std::size_t>(modules_in_level(level));
  for (std::size_t i = 0; complete && i < modules.size(); ++i)
    if (modules[i].value != static_cast<std::int32_t>(i)) throw std::invalid_argument("a body's modules must be listed in increasing order");
  try {
    return TrussSolver(t, tube_section(spec.tube).axial_stiffness_N, rigid_body_supports(t, level, complete),
                       complete ? fractal_elimination_order(t, level) : std::vector<int>{});
  } catch (const TrussError& e) {
    if (complete) throw;
    throw TrussError(fmt::format("a body of {} of its group's {} modules is a mechanism as a pin-jointed truss (modules "
                                 "joined at single corners turn about them): {}",
                                 modules.size(), modules_in_level(level), e.what()));
  }
}

Eigen::Matrix3d point_inertia(double m, const Eigen::Vector3d& r) {
  return m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
}

}  // namespace

BodyTruss::BodyTruss(const ModuleSpec& spec, int level, std::span<const ModuleId> modules, bool with_latch,
                     std::span<const VertexMass> payloads, std::span<const MassProperties> module_mass)
    : modules_(modules.begin(), modules.end()), solver_(make_solver(spec, level, modules)) {
  if (module_mass.size() != modules.size()) throw std::invalid_argument("one mass per module of the body");
  const Truss& t = solver_.truss();
  const TrussJointIndex joint(t);
  const ModuleGeometry g = module_geometry(spec);
  const double unit_m = g.submodule_circumradius_m;
  std::vector<int> index_of(static_cast<std::size_t>(modules_in_level(level)), -1);
  for (std::size_t i = 0; i < modules.size(); ++i) index_of[static_cast<std::size_t>(modules[i].value)] = static_cast<int>(i);

  module_.resize(modules.size());
  for (std::size_t i = 0; i < modules.size(); ++i) {
    Module& m = module_[i];
    const int id = modules[i].value;
    for (const JointMass& jm : module_joint_masses(spec, level, t, joint, id, with_latch)) {
      m.joints.push_back(jm.joint);
      m.masses.push_back({static_cast<int>(m.joints.size()) - 1, jm.mass_kg});
    }
    const auto slot_of = [&](int j) {
      const auto it = std::find(m.joints.begin(), m.joints.end(), j);
      if (it == m.joints.end()) throw std::logic_error("a submodule joint is not among its module's joints");
      return static_cast<int>(it - m.joints.begin());
    };
    for (const VertexMass& p : payloads)
      if (p.module.value == id) m.masses[static_cast<std::size_t>(slot_of(joint(module_vertex_lattice(p.module, level, p.vertex))))].mass_kg += p.mass_kg;
    for (int c = 0; c < 4; ++c) m.corner_slot[static_cast<std::size_t>(c)] = slot_of(joint(module_vertex_lattice(modules[i], level, c)));
    // The couple's arms, and the inertia the lumped masses leave out.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const int j : m.joints) centroid += t.joints_m[static_cast<std::size_t>(j)] / static_cast<double>(m.joints.size());
    Eigen::Matrix3d arms = Eigen::Matrix3d::Zero();
    for (const int j : m.joints) {
      m.q_m.push_back(t.joints_m[static_cast<std::size_t>(j)] - centroid);
      arms += point_inertia(1.0, m.q_m.back());
    }
    m.couple_inverse = arms.inverse();
    m.com_m = module_mass[i].com_m;
    Eigen::Matrix3d lumped = Eigen::Matrix3d::Zero();
    for (const JointMass& jm : m.masses)
      lumped += point_inertia(jm.mass_kg, t.joints_m[static_cast<std::size_t>(m.joints[static_cast<std::size_t>(jm.joint)])] - m.com_m);
    m.residual_inertia_kgm2 = module_mass[i].inertia_kgm2 - lumped;
    // Its rotors, k = 1..4 in submodule k - 1.
    const Eigen::Vector3d centre = module_centre_lattice(modules[i], level).position(unit_m);
    for (int s = 0; s < 4; ++s) {
      const std::array<int, 4> v = submodule_joints(joint, level, id, s);
      RotorMap r;
      r.weight = barycentric_weights(t, v, centre + g.rotors[static_cast<std::size_t>(s)].pos_B);
      r.couple = base_couple(t, v);
      for (int k = 0; k < 4; ++k) r.slot[static_cast<std::size_t>(k)] = slot_of(v[static_cast<std::size_t>(k)]);
      for (int k = 0; k < 3; ++k) r.couple.joint[static_cast<std::size_t>(k)] = r.slot[static_cast<std::size_t>(k)];
      rotor_.push_back(r);
    }
  }
  // Ports between two of the body's modules, with module_b's members at the joint.
  std::vector<std::vector<int>> members_of(modules.size());
  for (std::size_t k = 0; k < t.members.size(); ++k) members_of[static_cast<std::size_t>(index_of[static_cast<std::size_t>(t.member_module[k])])].push_back(static_cast<int>(k));
  for (const Port& p : assembly_ports(level)) {
    const int a = index_of[static_cast<std::size_t>(p.module_a.value)], b = index_of[static_cast<std::size_t>(p.module_b.value)];
    if (a < 0 || b < 0) continue;
    PortMap pm;
    pm.load.port = p;
    pm.load.joint = joint(p.point);
    pm.module_a = a;
    pm.module_b = b;
    const auto& jb = module_[static_cast<std::size_t>(b)].joints;
    pm.slot_b = static_cast<int>(std::find(jb.begin(), jb.end(), pm.load.joint) - jb.begin());
    for (const int k : members_of[static_cast<std::size_t>(b)]) {
      const auto [x, y] = t.members[static_cast<std::size_t>(k)];
      if (x != pm.load.joint && y != pm.load.joint) continue;
      const int far = x == pm.load.joint ? y : x;
      pm.members_b.emplace_back(k, (t.joints_m[static_cast<std::size_t>(far)] - t.joints_m[static_cast<std::size_t>(pm.load.joint)]).normalized());
    }
    port_.push_back(std::move(pm));
  }
  local_.assign(10 * modules.size(), Eigen::Vector3d::Zero());
  joint_load_.assign(t.joints_m.size(), Eigen::Vector3d::Zero());
}

std::vector<Port> BodyTruss::ports() const {
  std::vector<Port> out;
  for (const PortMap& p : port_) out.push_back(p.load.port);
  return out;
}

std::span<const Eigen::Vector3d> BodyTruss::last_module_loads(std::size_t module) const {
  return std::span<const Eigen::Vector3d>(local_).subspan(10 * module, module_[module].joints.size());
}

void BodyTruss::solve(const BodyMotion& motion, const BodyExternalLoads& loads, BodyTrussResult& out) const {
  const std::size_t n = modules_.size();
  if (loads.rotor_force_N.size() != 4 * n || loads.rotor_couple_Nm.size() != 4 * n || loads.module_force_N.size() != n ||
      loads.module_couple_Nm.size() != n)
    throw std::invalid_argument(fmt::format("loads for a body of {} modules: 4 per module for the rotors, 1 per module else", n));
  const Truss& t = solver_.truss();
  const Eigen::Vector3d& w = motion.omega_rad_s;
  const Eigen::Vector3d& alpha = motion.alpha_rad_s2;
  // What each mass sees besides its own acceleration: g - a_com - alpha x r - omega x (omega x r).
  const auto field = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d r = x - motion.com_m;
    return Eigen::Vector3d(motion.gravity_m_s2 - motion.accel_m_s2 - alpha.cross(r) - w.cross(w.cross(r)));
  };
  std::fill(local_.begin(), local_.end(), Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    const Module& m = module_[i];
    Eigen::Vector3d* at = &local_[10 * i];
    for (const JointMass& jm : m.masses)
      at[jm.joint] += jm.mass_kg * field(t.joints_m[static_cast<std::size_t>(m.joints[static_cast<std::size_t>(jm.joint)])]);
    // The inertia the lumped masses miss, and the drag's couple: forces lambda x q_k at its joints
    // (sum zero, moment sum q_k x (lambda x q_k) = arms lambda = the couple).
    const Eigen::Matrix3d& di = m.residual_inertia_kgm2;
    const Eigen::Vector3d couple = -(di * alpha + w.cross(di * w)) + loads.module_couple_Nm[i];
    const Eigen::Vector3d lambda = m.couple_inverse * couple;
    for (std::size_t k = 0; k < m.joints.size(); ++k) at[k] += lambda.cross(m.q_m[k]);
    // The drag force at the centroid: a quarter at each corner.
    for (const int c : m.corner_slot) at[c] += 0.25 * loads.module_force_N[i];
    for (std::size_t k = 0; k < 4; ++k) {
      const RotorMap& r = rotor_[4 * i + k];
      for (std::size_t j = 0; j < 4; ++j) at[r.slot[j]] += r.weight[static_cast<Eigen::Index>(j)] * loads.rotor_force_N[4 * i + k];
      Eigen::Vector3d* base[3] = {&at[r.couple.joint[0]], &at[r.couple.joint[1]], &at[r.couple.joint[2]]};
      add_base_couple(r.couple, loads.rotor_couple_Nm[4 * i + k], base);
    }
  }
  std::fill(joint_load_.begin(), joint_load_.end(), Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < module_[i].joints.size(); ++k) joint_load_[static_cast<std::size_t>(module_[i].joints[k])] += local_[10 * i + k];
  TrussSolution s = solver_.solve(joint_load_);
  out.residual_N = 0.0;
  for (const Eigen::Vector3d& r : s.support_reaction_N) out.residual_N = std::max(out.residual_N, r.norm());
  // The largest |axial force| per module, then each port: module_b's side (its members' pull
  // and its own loads at the joint) on module_a's.
  std::vector<double> largest(n, 0.0);
  for (std::size_t k = 0; k < s.axial_force_N.size(); ++k) {
    double& x = largest[k / 24];
    x = std::max(x, std::abs(s.axial_force_N[k]));
  }
  out.ports.resize(port_.size());
  for (std::size_t p = 0; p < port_.size(); ++p) {
    const PortMap& pm = port_[p];
    PortLoad& l = out.ports[p];
    l = pm.load;
    l.force_N = local_[10 * static_cast<std::size_t>(pm.module_b) + static_cast<std::size_t>(pm.slot_b)];
    for (const auto& [k, u] : pm.members_b) l.force_N += s.axial_force_N[static_cast<std::size_t>(k)] * u;
    l.axial_max_N = std::max(largest[static_cast<std::size_t>(pm.module_a)], largest[static_cast<std::size_t>(pm.module_b)]);
  }
  out.axial_force_N = std::move(s.axial_force_N);
}

}  // namespace ftasim::assembly
