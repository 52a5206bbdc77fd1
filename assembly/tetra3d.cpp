// The 3D-Tetracopter's configurations: each one's wrench from the rotor model, its zero-torque LP, its exact largest lift, and the classes under the tetrahedron's symmetry.
#include "assembly/tetra3d.h"

#include <algorithm>
#include <map>
#include <numeric>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <fmt/core.h>

#include "assembly/column_lp.h"
#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"

namespace ftasim::assembly {

Eigen::Matrix<double, 6, 4> tetra3d_wrench(const ModuleSpec& spec, const Tetra3dConfig& c) {
  const double r = module_geometry(spec).module_circumradius_m;
  const auto& p = vertex_directions();
  Eigen::Matrix<double, 6, 4> w;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d centre = -(r / 3.0) * p[static_cast<std::size_t>(i)];  // face i's centroid
    const Eigen::Vector3d axis = -c.outward[static_cast<std::size_t>(i)] * p[static_cast<std::size_t>(i)];  // thrust direction
    const Eigen::Vector3d force = spec.rotor.k_thrust_N_per_rad2s2 * axis;
    w.block<3, 1>(0, i) = force;
    w.block<3, 1>(3, i) = centre.cross(force) - c.spin[static_cast<std::size_t>(i)] * spec.rotor.k_drag_Nm_per_rad2s2 * axis;
  }
  return w;
}

namespace {

// Zero net torque for some non-zero F in [0, 1]^4 (F = w^2 / w_max^2): max sum F subject to the
// three torque rows being zero, positive at the optimum.
bool has_zero_torque(const Eigen::Matrix<double, 6, 4>& w) {
  detail::ColumnLp lp;
  const double scale = w.bottomRows<3>().cwiseAbs().maxCoeff();
  for (int r = 0; r < 3; ++r) lp.add_row(0.0, 0.0);
  for (int i = 0; i < 4; ++i) {
    std::vector<std::pair<int, double>> entries;
    for (int r = 0; r < 3; ++r) entries.emplace_back(r, w(3 + r, i) / scale);
    lp.add_column(entries, 0.0, 1.0, -1.0);  // Clp minimises
  }
  const std::vector<double> x = lp.solve();
  return !x.empty() && std::accumulate(x.begin(), x.end(), 0.0) > 1e-9;
}

}  // namespace

Tetra3dEquilibrium tetra3d_equilibrium(const ModuleSpec& spec, const Tetra3dConfig& c) {
  const Eigen::Matrix<double, 6, 4> w = tetra3d_wrench(spec, c);
  Tetra3dEquilibrium out;
  out.zero_torque = has_zero_torque(w);
  if (!out.zero_torque) return out;
  // The vertices of {F in [0, 1]^4 : torque = 0}: every rotor at 0, at 1 or free, the free ones
  // solved from the torque rows (a vertex has at most three free rotors).
  const double unit_thrust = spec.rotor.k_thrust_N_per_rad2s2;
  const double torque_scale = w.bottomRows<3>().cwiseAbs().maxCoeff();
  for (int code = 0; code < 81; ++code) {
    std::array<int, 4> state{};  // 0: at 0, 1: at 1, 2: free
    for (int i = 0, k = code; i < 4; ++i, k /= 3) state[static_cast<std::size_t>(i)] = k % 3;
    std::vector<int> free;
    Eigen::Vector4d f = Eigen::Vector4d::Zero();
    for (int i = 0; i < 4; ++i) {
      if (state[static_cast<std::size_t>(i)] == 2) free.push_back(i);
      else f[i] = state[static_cast<std::size_t>(i)];
    }
    if (free.size() == 4) continue;
    if (!free.empty()) {
      Eigen::MatrixXd a(3, static_cast<Eigen::Index>(free.size()));
      for (std::size_t k = 0; k < free.size(); ++k) a.col(static_cast<Eigen::Index>(k)) = w.block<3, 1>(3, free[k]);
      const Eigen::Vector3d rhs = -(w.bottomRows<3>() * f);
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
      if (qr.rank() < static_cast<Eigen::Index>(free.size())) continue;  // not a vertex: a line of solutions
      const Eigen::VectorXd x = qr.solve(rhs);
      for (std::size_t k = 0; k < free.size(); ++k) f[free[k]] = x[static_cast<Eigen::Index>(k)];
    }
    if ((f.array() < -1e-12).any() || (f.array() > 1.0 + 1e-12).any()) continue;
    if ((w.bottomRows<3>() * f).norm() > 1e-12 * torque_scale) continue;
    const Eigen::Vector3d force = w.topRows<3>() * f;
    const double lift = force.norm() / unit_thrust;
    if (lift > out.lift_over_rotor_thrust + 1e-12) {
      out.lift_over_rotor_thrust = lift;
      for (int i = 0; i < 4; ++i) out.thrust_fraction[static_cast<std::size_t>(i)] = std::clamp(f[i], 0.0, 1.0);
      out.hover_axis_body = force.normalized();
    }
  }
  out.usable = out.lift_over_rotor_thrust > 1e-9;
  return out;
}

Tetra3dConfig tetra3d_config(int k) {
  Tetra3dConfig c;
  for (int i = 0; i < 4; ++i) {
    c.outward[static_cast<std::size_t>(i)] = (k >> i) & 1 ? 1 : -1;
    c.spin[static_cast<std::size_t>(i)] = (k >> (4 + i)) & 1 ? 1 : -1;
  }
  return c;
}

namespace {

// The tetrahedron's twelve rotations as permutations of its vertices (and so of its faces): the
// even permutations of four.
std::vector<std::array<int, 4>> rotations() {
  std::vector<std::array<int, 4>> out;
  std::array<int, 4> p{0, 1, 2, 3};
  do {
    int inversions = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) inversions += p[static_cast<std::size_t>(i)] > p[static_cast<std::size_t>(j)];
    if (inversions % 2 == 0) out.push_back(p);
  } while (std::next_permutation(p.begin(), p.end()));
  return out;
}

int number_of(const Tetra3dConfig& c) {
  int k = 0;
  for (int i = 0; i < 4; ++i) {
    if (c.outward[static_cast<std::size_t>(i)] > 0) k |= 1 << i;
    if (c.spin[static_cast<std::size_t>(i)] > 0) k |= 1 << (4 + i);
  }
  return k;
}

// The least configuration number in c's orbit under the rotations and the mirror of all spins.
int orbit_key(const Tetra3dConfig& c, const std::vector<std::array<int, 4>>& rot) {
  int key = 256;
  for (const auto& perm : rot)
    for (const int mirror : {1, -1}) {
      Tetra3dConfig t;
      for (int i = 0; i < 4; ++i) {
        t.outward[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)])] = c.outward[static_cast<std::size_t>(i)];
        t.spin[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)])] = mirror * c.spin[static_cast<std::size_t>(i)];
      }
      key = std::min(key, number_of(t));
    }
  return key;
}

}  // namespace

Tetra3dReport tetra3d_report(const ModuleSpec& spec) {
  Tetra3dReport report;
  const std::vector<std::array<int, 4>> rot = rotations();
  std::map<int, Tetra3dClass> by_key;
  for (int k = 0; k < 256; ++k) {
    const Tetra3dConfig c = tetra3d_config(k);
    const Tetra3dEquilibrium e = tetra3d_equilibrium(spec, c);
    report.zero_torque += e.zero_torque ? 1 : 0;
    if (!e.usable) continue;
    ++report.usable;
    auto [it, fresh] = by_key.try_emplace(orbit_key(c, rot));
    Tetra3dClass& cls = it->second;
    if (fresh) {
      cls.outward_rotors = static_cast<int>(std::count(c.outward.begin(), c.outward.end(), 1));
      cls.representative = c;  // the first met: the least number
      cls.equilibrium = e;
    }
    ++cls.members;
  }
  for (auto& [key, cls] : by_key) report.classes.push_back(cls);
  std::stable_sort(report.classes.begin(), report.classes.end(),
                   [](const Tetra3dClass& a, const Tetra3dClass& b) { return a.outward_rotors < b.outward_rotors; });
  // Names by the rotors thrusting outward; a letter where two classes share that count.
  for (std::size_t i = 0; i < report.classes.size(); ++i) {
    Tetra3dClass& cls = report.classes[i];
    cls.name = fmt::format("{} out, {} in", cls.outward_rotors, 4 - cls.outward_rotors);
    const auto same = [&](const Tetra3dClass& o) { return o.outward_rotors == cls.outward_rotors; };
    if (std::count_if(report.classes.begin(), report.classes.end(), same) > 1) {
      const auto first = std::find_if(report.classes.begin(), report.classes.end(), same);
      cls.name += fmt::format(" ({})", static_cast<char>('a' + (report.classes.begin() + static_cast<std::ptrdiff_t>(i) - first)));
    }
  }
  return report;
}

}  // namespace ftasim::assembly
