// The assembly's truss at the submodule level: joint merging on the exact lattice, stiffness, rank.
#include "assembly/truss.h"

#include <algorithm>
#include <unordered_map>

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>

#include "assembly/fractal.h"
#include "assembly/ids.h"

namespace ftasim::assembly {

Truss assembly_truss(double submodule_edge_m, int level) {
  Truss truss;
  const double unit_m = circumradius_m(submodule_edge_m);
  const std::int64_t modules = modules_in_level(level);
  truss.tetrahedra = static_cast<int>(4 * modules);
  std::unordered_map<LatticePoint, int, LatticePointHash> index;
  index.reserve(static_cast<std::size_t>(8 * modules + 2));
  truss.members.reserve(static_cast<std::size_t>(6 * truss.tetrahedra));
  for (std::int64_t m = 0; m < modules; ++m) {
    for (int s = 0; s < 4; ++s) {
      const LatticePoint centre = submodule_centre_lattice(ModuleId{static_cast<std::int32_t>(m)}, level, s);
      std::array<int, 4> corner{};
      for (int j = 0; j < 4; ++j) {
        LatticePoint v = centre;
        v.add(j, 1);
        auto [it, inserted] = index.try_emplace(v, static_cast<int>(truss.joint_lattice.size()));
        if (inserted) {
          truss.joint_lattice.push_back(v);
          truss.joints_m.push_back(v.position(unit_m));
        }
        corner[j] = it->second;
      }
      for (int j = 0; j < 4; ++j)
        for (int k = j + 1; k < 4; ++k)
          truss.members.push_back({std::min(corner[j], corner[k]), std::max(corner[j], corner[k])});
    }
  }
  return truss;
}

std::vector<Support> base_supports(const Truss& truss, int level) {
  // The assembly's base corners are its vertices p_1..p_3: 2^(n+1) r_a p_i.
  std::array<int, 3> corner{-1, -1, -1};
  for (int i = 0; i < 3; ++i) {
    LatticePoint target;
    target.add(i, std::int64_t{2} << level);
    const auto it = std::find(truss.joint_lattice.begin(), truss.joint_lattice.end(), target);
    corner[i] = static_cast<int>(it - truss.joint_lattice.begin());
  }
  const Eigen::Vector3d edge = (truss.joints_m[corner[1]] - truss.joints_m[corner[0]]).normalized();
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(edge).normalized();
  return {
      {corner[0], Eigen::Vector3d::UnitX()}, {corner[0], Eigen::Vector3d::UnitY()},
      {corner[0], Eigen::Vector3d::UnitZ()}, {corner[1], across},
      {corner[1], Eigen::Vector3d::UnitZ()}, {corner[2], Eigen::Vector3d::UnitZ()},
  };
}

Eigen::SparseMatrix<double> stiffness_matrix(const Truss& truss, double axial_stiffness_N,
                                             const std::vector<Support>& supports, double support_N_per_m) {
  // Assembled by 3x3 joint blocks straight into compressed columns: at 10^5 members a triplet
  // list (36 entries a member, sorted afterwards) took most of the analysis time.
  const std::size_t joints = truss.joints_m.size();
  std::vector<std::vector<std::pair<int, Eigen::Matrix3d>>> column(joints);
  const auto add_block = [&](int row, int col, const Eigen::Matrix3d& block) {
    auto& blocks = column[col];
    for (auto& [r, b] : blocks) {
      if (r == row) {
        b += block;
        return;
      }
    }
    blocks.emplace_back(row, block);
  };
  for (const auto& [a, b] : truss.members) {
    const Eigen::Vector3d d = truss.joints_m[b] - truss.joints_m[a];
    const double length = d.norm();
    const Eigen::Vector3d u = d / length;
    const Eigen::Matrix3d k = axial_stiffness_N / length * (u * u.transpose());
    add_block(a, a, k);
    add_block(b, b, k);
    add_block(a, b, -k);
    add_block(b, a, -k);
  }
  for (const auto& s : supports) add_block(s.joint, s.joint, support_N_per_m * (s.direction * s.direction.transpose()));

  std::size_t nonzeros = 0;
  for (auto& blocks : column) {
    std::sort(blocks.begin(), blocks.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    nonzeros += 9 * blocks.size();
  }
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(joints);
  Eigen::SparseMatrix<double> k(n, n);
  k.reserve(static_cast<Eigen::Index>(nonzeros));
  for (std::size_t j = 0; j < joints; ++j) {
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index col = 3 * static_cast<Eigen::Index>(j) + c;
      k.startVec(col);
      for (const auto& [row_joint, block] : column[j])
        for (int r = 0; r < 3; ++r) k.insertBack(3 * static_cast<Eigen::Index>(row_joint) + r, col) = block(r, c);
    }
  }
  k.finalize();
  return k;
}

bool has_full_rank(const Eigen::SparseMatrix<double>& k, double relative_tolerance) {
  // The fractal has separators of a few joints per level, so with AMD ordering the factor
  // stays nearly as sparse as k itself: linear cost in the joint count.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(k);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::VectorXd d = ldlt.vectorD();
  const double largest = d.cwiseAbs().maxCoeff();
  return d.minCoeff() > relative_tolerance * largest;
}

TopologyReport truss_topology(const Truss& truss, int level) {
  TopologyReport r;
  r.level = level;
  r.tetrahedra = truss.tetrahedra;
  r.members = static_cast<int>(truss.members.size());
  r.joints = static_cast<int>(truss.joints_m.size());
  const bool counts_match = r.members + 6 == 3 * r.joints;
  // Unit stiffness: rank does not depend on the material, and unit values keep the pivots well scaled.
  r.statically_determinate =
      counts_match && has_full_rank(stiffness_matrix(truss, 1.0, base_supports(truss, level), 1.0));
  return r;
}

}  // namespace ftasim::assembly
