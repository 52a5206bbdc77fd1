// The truss's joint loads: part weights split as PHYSICS.md 5 asks, rotor thrusts from the hover allocation, reaction couples, payloads.
#include "assembly/truss_loads.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <fmt/core.h>

#include "assembly/allocation.h"
#include "assembly/assembly_mass.h"
#include "assembly/fractal.h"
#include "assembly/gravity.h"
#include "assembly/module_geometry.h"
#include "assembly/rotor_set.h"

namespace ftasim::assembly {

TrussJointIndex::TrussJointIndex(const Truss& truss) {
  index_.reserve(truss.joint_lattice.size());
  for (std::size_t i = 0; i < truss.joint_lattice.size(); ++i) index_.emplace(truss.joint_lattice[i], static_cast<int>(i));
}

int TrussJointIndex::operator()(const LatticePoint& p) const {
  const auto it = index_.find(p);
  if (it == index_.end()) throw std::invalid_argument("a part's vertex is not a joint of the truss (another level's truss?)");
  return it->second;
}

std::array<int, 4> submodule_joints(const TrussJointIndex& joint, int level, int module, int sub) {
  std::array<int, 4> out{};
  for (int j = 0; j < 4; ++j) {
    LatticePoint v = submodule_centre_lattice(ModuleId{module}, level, sub);
    v.add(j, 1);
    out[static_cast<std::size_t>(j)] = joint(v);
  }
  return out;
}

// Weights w with sum 1 and sum w_i v_i = point: a split by them keeps a force's resultant and its moment.
Eigen::Vector4d barycentric_weights(const Truss& truss, const std::array<int, 4>& joints, const Eigen::Vector3d& point_m) {
  Eigen::Matrix4d a;
  Eigen::Vector4d b;
  for (int j = 0; j < 4; ++j) {
    a.block<3, 1>(0, j) = truss.joints_m[static_cast<std::size_t>(joints[static_cast<std::size_t>(j)])];
    a(3, j) = 1.0;
  }
  b << point_m, 1.0;
  return a.partialPivLu().solve(b);
}

BaseCouple base_couple(const Truss& truss, const std::array<int, 4>& v) {
  // The base triangle (vertices p_1..p_3 of the submodule) is horizontal: q_i from its centroid.
  BaseCouple c;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int j = 0; j < 3; ++j) centroid += truss.joints_m[static_cast<std::size_t>(v[static_cast<std::size_t>(j)])] / 3.0;
  Eigen::Matrix3d a;
  for (int j = 0; j < 3; ++j) {
    const auto k = static_cast<std::size_t>(j);
    c.joint[k] = v[k];
    c.q_m[k] = truss.joints_m[static_cast<std::size_t>(v[k])] - centroid;
    c.sum_q2_m2 += c.q_m[k].squaredNorm();
    // Vertical forces f_j e_z: their sum and their moment q_j x f_j e_z = f_j (q_y, -q_x, 0).
    a.col(j) << 1.0, c.q_m[k].y(), -c.q_m[k].x();
  }
  c.vertical_inverse = a.inverse();
  return c;
}

void add_base_couple(const BaseCouple& c, const Eigen::Vector3d& couple_Nm, Eigen::Vector3d* loads_at_joint[3]) {
  // About the vertical: forces e_z x q_j (in the base plane), scaled so that sum q_j x F_j =
  // torque e_z; about a horizontal axis: vertical forces with zero sum. Both sum to zero.
  const Eigen::Vector3d f = c.vertical_inverse * Eigen::Vector3d(0.0, couple_Nm.x(), couple_Nm.y());
  for (int j = 0; j < 3; ++j) {
    const auto k = static_cast<std::size_t>(j);
    *loads_at_joint[k] += couple_Nm.z() / c.sum_q2_m2 * Eigen::Vector3d::UnitZ().cross(c.q_m[k]) + f[j] * Eigen::Vector3d::UnitZ();
  }
}

namespace {

void split_barycentric(const Truss& truss, const std::array<int, 4>& joints, const Eigen::Vector3d& point_m,
                       const Eigen::Vector3d& force_N, std::vector<Eigen::Vector3d>& loads) {
  const Eigen::Vector4d w = barycentric_weights(truss, joints, point_m);
  for (int j = 0; j < 4; ++j) loads[static_cast<std::size_t>(joints[static_cast<std::size_t>(j)])] += w[j] * force_N;
}

void couple_at_base(const Truss& truss, const std::array<int, 4>& v, double torque_z_Nm, std::vector<Eigen::Vector3d>& loads) {
  const BaseCouple c = base_couple(truss, v);
  for (int j = 0; j < 3; ++j)
    loads[static_cast<std::size_t>(c.joint[static_cast<std::size_t>(j)])] += torque_z_Nm / c.sum_q2_m2 * Eigen::Vector3d::UnitZ().cross(c.q_m[static_cast<std::size_t>(j)]);
}

}  // namespace

void add_submodule_force(const Truss& truss, int level, int module, int sub, const Eigen::Vector3d& point_m,
                         const Eigen::Vector3d& force_N, std::vector<Eigen::Vector3d>& loads) {
  split_barycentric(truss, submodule_joints(TrussJointIndex(truss), level, module, sub), point_m, force_N, loads);
}

void add_submodule_couple(const Truss& truss, int level, int module, int sub, double torque_z_Nm,
                          std::vector<Eigen::Vector3d>& loads) {
  couple_at_base(truss, submodule_joints(TrussJointIndex(truss), level, module, sub), torque_z_Nm, loads);
}

void add_submodule_couple(const Truss& truss, int level, int module, int sub, const Eigen::Vector3d& couple_Nm,
                          std::vector<Eigen::Vector3d>& loads) {
  const BaseCouple c = base_couple(truss, submodule_joints(TrussJointIndex(truss), level, module, sub));
  Eigen::Vector3d* at[3];
  for (int j = 0; j < 3; ++j) at[j] = &loads[static_cast<std::size_t>(c.joint[static_cast<std::size_t>(j)])];
  add_base_couple(c, couple_Nm, at);
}

std::vector<JointMass> module_joint_masses(const ModuleSpec& spec, int level, const Truss& truss, const TrussJointIndex& joint,
                                           int module, bool with_latch) {
  const ModuleGeometry g = module_geometry(spec);
  const PartsSpec& p = spec.parts;
  const double unit_m = g.submodule_circumradius_m;
  const Eigen::Vector3d centre = module_centre_lattice(ModuleId{module}, level).position(unit_m);
  // Its ten joints: the four corners, and the six others (its central octahedron's vertices).
  std::array<int, 4> corner{};
  for (int j = 0; j < 4; ++j) corner[static_cast<std::size_t>(j)] = joint(module_vertex_lattice(ModuleId{module}, level, j));
  std::vector<JointMass> out;
  const auto add = [&](int j, double kg) {
    for (JointMass& m : out)
      if (m.joint == j) {
        m.mass_kg += kg;
        return;
      }
    out.push_back({j, kg});
  };
  for (int s = 0; s < 4; ++s) {
    const std::array<int, 4> v = submodule_joints(joint, level, module, s);
    for (const int j : v) add(j, 0.0);  // every joint listed, in the order the submodules meet them
    // The rotor's parts, at its hub in submodule s (rotor k = s + 1 sits in submodule k).
    const double at_rotor_kg = p.motor_kg + p.esc_kg + p.propeller_kg + p.arm_mounts_kg / 4.0;
    const Eigen::Vector4d w = barycentric_weights(truss, v, centre + g.rotors[static_cast<std::size_t>(s)].pos_B);
    for (int j = 0; j < 4; ++j) add(v[static_cast<std::size_t>(j)], w[j] * at_rotor_kg);
    // Its six tubes, half at each end: three at each of the submodule's vertices.
    for (const int j : v) add(j, 3.0 * 0.5 * p.tube_kg);
  }
  for (JointMass& m : out) m.mass_kg += p.connectors_kg / static_cast<double>(out.size());
  // The central plate in sixths on the octahedron's vertices, whose centre it is; a plate offset
  // from the centre moves weight between opposite vertices, w_k = 1/6 + q_k . offset / (2 r^2)
  // (q_k the vertex from the centre, r its length: sum w_k = 1 and sum w_k q_k = offset).
  const double plate_kg = p.battery_kg + p.electronics_kg + p.wiring_kg;
  const Eigen::Vector3d offset(p.plate_offset_m[0], p.plate_offset_m[1], p.plate_offset_m[2]);
  for (JointMass& m : out) {
    if (std::find(corner.begin(), corner.end(), m.joint) != corner.end()) continue;
    const Eigen::Vector3d q = truss.joints_m[static_cast<std::size_t>(m.joint)] - centre;
    const double w = offset.isZero() ? 1.0 / 6.0 : 1.0 / 6.0 + q.dot(offset) / (2.0 * q.squaredNorm());
    m.mass_kg += plate_kg * w;
  }
  if (with_latch)
    for (const int j : corner) add(j, spec.latch.mass_kg / 4.0);
  return out;
}

std::vector<Eigen::Vector3d> weight_joint_loads(const ModuleSpec& spec, int level, const Truss& truss) {
  const Eigen::Vector3d down(0.0, 0.0, -kGravity_m_s2);
  const bool latch = latch_on(spec.latch, level);
  const TrussJointIndex joint(truss);
  std::vector<Eigen::Vector3d> loads(truss.joints_m.size(), Eigen::Vector3d::Zero());
  const auto modules = static_cast<int>(modules_in_level(level));
  for (int m = 0; m < modules; ++m)
    for (const JointMass& j : module_joint_masses(spec, level, truss, joint, m, latch)) loads[static_cast<std::size_t>(j.joint)] += j.mass_kg * down;
  return loads;
}

int top_vertex_joint(const Truss& truss, int level) {
  return TrussJointIndex(truss)(module_vertex_lattice(ModuleId{static_cast<std::int32_t>(modules_in_level(level) - 1)}, level, 3));
}

std::vector<int> bottom_corner_joints(const Truss& truss, int level) {
  const TrussJointIndex joint(truss);
  const auto step = static_cast<std::int32_t>((modules_in_level(level) - 1) / 3);  // the module whose digits are all i
  std::vector<int> out;
  for (int i = 0; i < 3; ++i) out.push_back(joint(module_vertex_lattice(ModuleId{i * step}, level, i)));
  return out;
}

TrussLoadCase truss_load_case(const ModuleSpec& spec, int level, const Truss& truss, TrussCase which, double payload_kg) {
  if (!(payload_kg >= 0.0)) throw std::invalid_argument(fmt::format("payload {} kg: it must be 0 or more", payload_kg));
  TrussLoadCase out;
  out.joint_load_N = weight_joint_loads(spec, level, truss);
  const Eigen::Vector3d down(0.0, 0.0, -kGravity_m_s2);
  const auto last = static_cast<std::int32_t>(modules_in_level(level) - 1);
  std::vector<VertexMass> payload;
  if (which == TrussCase::Corners) {
    const std::vector<int> corners = bottom_corner_joints(truss, level);
    for (int i = 0; i < 3; ++i) {
      out.joint_load_N[static_cast<std::size_t>(corners[static_cast<std::size_t>(i)])] += payload_kg / 3.0 * down;
      payload.push_back({ModuleId{i * (last / 3)}, i, payload_kg / 3.0});
    }
  } else {
    out.joint_load_N[static_cast<std::size_t>(top_vertex_joint(truss, level))] += payload_kg * down;
    payload.push_back({ModuleId{last}, 3, payload_kg});
  }
  const AssemblyMass mass = assembly_mass(spec, level, payload);
  out.weight_N = mass.total.mass_kg * kGravity_m_s2;
  if (which == TrussCase::Rest) return out;

  // Hovering: the hover allocation of the whole weight about the com, bounds lifted (thrust only
  // pushes: F >= 0), and whether the real bounds would allow it.
  const std::vector<Rotor> rotors = assembly_rotors(spec, level);
  const RotorSpec& r = spec.rotor;
  const Effectiveness b = effectiveness_matrix(rotors, mass.total.com_m, r.k_thrust_N_per_rad2s2, r.k_drag_Nm_per_rad2s2);
  const std::size_t n = rotors.size();
  std::vector<double> lower(n, 0.0), upper(n, std::numeric_limits<double>::infinity()), preferred(n, 0.0), f(n, 0.0);
  Allocator allocator(b);
  const AllocationResult a = allocator.allocate(Eigen::Vector4d(out.weight_N, 0, 0, 0), lower, upper, preferred, f);
  if (a.saturated) throw std::invalid_argument("the rotors cannot balance this case even without their upper bounds");
  std::vector<double> real_lower(n, r.speed_min_rad_s * r.speed_min_rad_s), real_upper(n, r.speed_max_rad_s * r.speed_max_rad_s);
  out.hover_feasible = can_hover(b, out.weight_N, real_lower, real_upper);
  out.rotor_thrust_N.resize(n);
  const TrussJointIndex joint(truss);
  for (std::size_t j = 0; j < n; ++j) {
    const std::array<int, 4> v = submodule_joints(joint, level, static_cast<int>(j / 4), static_cast<int>(j % 4));
    const double thrust = rotors[j].efficiency * r.k_thrust_N_per_rad2s2 * f[j];
    out.rotor_thrust_N[j] = thrust;
    split_barycentric(truss, v, rotors[j].pos_m, thrust * rotors[j].axis, out.joint_load_N);
    // Its reaction torque, -s k_D F about its axis (the vertical), as the allocation counts it.
    couple_at_base(truss, v, -rotors[j].spin * r.k_drag_Nm_per_rad2s2 * f[j], out.joint_load_N);
  }
  return out;
}

}  // namespace ftasim::assembly
