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

namespace {

// Joint indices by lattice point (the truss's own numbering).
class JointIndex {
 public:
  explicit JointIndex(const Truss& truss) {
    index_.reserve(truss.joint_lattice.size());
    for (std::size_t i = 0; i < truss.joint_lattice.size(); ++i) index_.emplace(truss.joint_lattice[i], static_cast<int>(i));
  }
  int operator()(const LatticePoint& p) const {
    const auto it = index_.find(p);
    if (it == index_.end()) throw std::invalid_argument("a part's vertex is not a joint of the truss (another level's truss?)");
    return it->second;
  }

 private:
  std::unordered_map<LatticePoint, int, LatticePointHash> index_;
};

std::array<int, 4> submodule_joints(const JointIndex& joint, int level, int module, int sub) {
  std::array<int, 4> out{};
  for (int j = 0; j < 4; ++j) {
    LatticePoint v = submodule_centre_lattice(ModuleId{module}, level, sub);
    v.add(j, 1);
    out[static_cast<std::size_t>(j)] = joint(v);
  }
  return out;
}

void split_barycentric(const Truss& truss, const std::array<int, 4>& joints, const Eigen::Vector3d& point_m,
                       const Eigen::Vector3d& force_N, std::vector<Eigen::Vector3d>& loads) {
  // Weights w with sum 1 and sum w_i v_i = point: the split keeps the resultant and its moment.
  Eigen::Matrix4d a;
  Eigen::Vector4d b;
  for (int j = 0; j < 4; ++j) {
    a.block<3, 1>(0, j) = truss.joints_m[static_cast<std::size_t>(joints[static_cast<std::size_t>(j)])];
    a(3, j) = 1.0;
  }
  b << point_m, 1.0;
  const Eigen::Vector4d w = a.partialPivLu().solve(b);
  for (int j = 0; j < 4; ++j) loads[static_cast<std::size_t>(joints[static_cast<std::size_t>(j)])] += w[j] * force_N;
}

void couple_at_base(const Truss& truss, const std::array<int, 4>& v, double torque_z_Nm, std::vector<Eigen::Vector3d>& loads) {
  // The base triangle (vertices p_1..p_3 of the submodule) is horizontal: forces e_z x q_i about
  // its centroid, scaled so that sum q_i x F_i = torque e_z; they sum to zero (sum q_i = 0).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int j = 0; j < 3; ++j) centroid += truss.joints_m[static_cast<std::size_t>(v[static_cast<std::size_t>(j)])] / 3.0;
  double sum_q2 = 0.0;
  std::array<Eigen::Vector3d, 3> q;
  for (int j = 0; j < 3; ++j) {
    q[static_cast<std::size_t>(j)] = truss.joints_m[static_cast<std::size_t>(v[static_cast<std::size_t>(j)])] - centroid;
    sum_q2 += q[static_cast<std::size_t>(j)].squaredNorm();
  }
  for (int j = 0; j < 3; ++j)
    loads[static_cast<std::size_t>(v[static_cast<std::size_t>(j)])] +=
        torque_z_Nm / sum_q2 * Eigen::Vector3d::UnitZ().cross(q[static_cast<std::size_t>(j)]);
}

}  // namespace

void add_submodule_force(const Truss& truss, int level, int module, int sub, const Eigen::Vector3d& point_m,
                         const Eigen::Vector3d& force_N, std::vector<Eigen::Vector3d>& loads) {
  split_barycentric(truss, submodule_joints(JointIndex(truss), level, module, sub), point_m, force_N, loads);
}

void add_submodule_couple(const Truss& truss, int level, int module, int sub, double torque_z_Nm,
                          std::vector<Eigen::Vector3d>& loads) {
  couple_at_base(truss, submodule_joints(JointIndex(truss), level, module, sub), torque_z_Nm, loads);
}

std::vector<Eigen::Vector3d> weight_joint_loads(const ModuleSpec& spec, int level, const Truss& truss) {
  const JointIndex joint(truss);
  const ModuleGeometry g = module_geometry(spec);
  const PartsSpec& p = spec.parts;
  const double unit_m = g.submodule_circumradius_m;
  const Eigen::Vector3d down(0.0, 0.0, -kGravity_m_s2);
  const bool latch = latch_on(spec.latch, level);
  std::vector<Eigen::Vector3d> loads(truss.joints_m.size(), Eigen::Vector3d::Zero());
  const auto modules = static_cast<int>(modules_in_level(level));
  for (int m = 0; m < modules; ++m) {
    const Eigen::Vector3d centre = module_centre_lattice(ModuleId{m}, level).position(unit_m);
    // Its ten joints: the four corners, and the six others (its central octahedron's vertices).
    std::array<int, 4> corner{};
    for (int j = 0; j < 4; ++j) corner[static_cast<std::size_t>(j)] = joint(module_vertex_lattice(ModuleId{m}, level, j));
    std::vector<int> mine;
    for (int s = 0; s < 4; ++s) {
      const std::array<int, 4> v = submodule_joints(joint, level, m, s);
      // The rotor's parts, at its hub in submodule s (rotor k = s + 1 sits in submodule k).
      const double at_rotor_kg = p.motor_kg + p.esc_kg + p.propeller_kg + p.arm_mounts_kg / 4.0;
      split_barycentric(truss, v, centre + g.rotors[static_cast<std::size_t>(s)].pos_B, at_rotor_kg * down, loads);
      // Its six tubes, half at each end.
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) {
          loads[static_cast<std::size_t>(v[static_cast<std::size_t>(a)])] += 0.5 * p.tube_kg * down;
          loads[static_cast<std::size_t>(v[static_cast<std::size_t>(b)])] += 0.5 * p.tube_kg * down;
        }
      for (const int j : v)
        if (std::find(mine.begin(), mine.end(), j) == mine.end()) mine.push_back(j);
    }
    for (const int j : mine) loads[static_cast<std::size_t>(j)] += p.connectors_kg / static_cast<double>(mine.size()) * down;
    const double plate_kg = p.battery_kg + p.electronics_kg + p.wiring_kg;
    for (const int j : mine)
      if (std::find(corner.begin(), corner.end(), j) == corner.end()) loads[static_cast<std::size_t>(j)] += plate_kg / 6.0 * down;
    if (latch)
      for (const int j : corner) loads[static_cast<std::size_t>(j)] += spec.latch.mass_kg / 4.0 * down;
  }
  return loads;
}

int top_vertex_joint(const Truss& truss, int level) {
  return JointIndex(truss)(module_vertex_lattice(ModuleId{static_cast<std::int32_t>(modules_in_level(level) - 1)}, level, 3));
}

std::vector<int> bottom_corner_joints(const Truss& truss, int level) {
  const JointIndex joint(truss);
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
  const JointIndex joint(truss);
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
