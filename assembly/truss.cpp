// The assembly's truss at the submodule level: joint merging on the exact lattice, stiffness, rank.
#include "assembly/truss.h"

#include <algorithm>
#include <unordered_map>

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/OrderingMethods>

#include "assembly/fractal.h"
#include "assembly/ids.h"

namespace ftasim::assembly {

Truss module_set_truss(double submodule_edge_m, int level, std::span<const ModuleId> modules) {
  Truss truss;
  const double unit_m = circumradius_m(submodule_edge_m);
  truss.tetrahedra = static_cast<int>(4 * modules.size());
  std::unordered_map<LatticePoint, int, LatticePointHash> index;
  index.reserve(8 * modules.size() + 2);
  truss.members.reserve(6 * static_cast<std::size_t>(truss.tetrahedra));
  truss.member_module.reserve(6 * static_cast<std::size_t>(truss.tetrahedra));
  for (const ModuleId m : modules) {
    for (int s = 0; s < 4; ++s) {
      const LatticePoint centre = submodule_centre_lattice(m, level, s);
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
        for (int k = j + 1; k < 4; ++k) {
          truss.members.push_back({std::min(corner[j], corner[k]), std::max(corner[j], corner[k])});
          truss.member_module.push_back(m.value);
        }
    }
  }
  return truss;
}

Truss assembly_truss(double submodule_edge_m, int level) {
  std::vector<ModuleId> all(static_cast<std::size_t>(modules_in_level(level)));
  for (std::size_t m = 0; m < all.size(); ++m) all[m] = ModuleId{static_cast<std::int32_t>(m)};
  return module_set_truss(submodule_edge_m, level, all);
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
  // Assembled by 3x3 joint blocks straight into compressed columns, each joint's column of blocks
  // in one flat array (its own block, then one per member): at 10^5 members a triplet list, or a
  // small vector per joint, spent more time allocating and sorting than the factorisation took.
  const std::size_t joints = truss.joints_m.size();
  std::vector<std::size_t> start(joints + 1, 0);
  for (const auto& [a, b] : truss.members) {
    ++start[a + 1];
    ++start[b + 1];
  }
  for (std::size_t j = 0; j < joints; ++j) start[j + 1] += start[j] + 1;  // +1: the diagonal block
  struct Block {
    int row;
    Eigen::Matrix3d value;
  };
  std::vector<Block> blocks(start[joints]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t j = 0; j < joints; ++j) blocks[fill[j]++] = {static_cast<int>(j), Eigen::Matrix3d::Zero()};
  for (const auto& [a, b] : truss.members) {
    const Eigen::Vector3d d = truss.joints_m[b] - truss.joints_m[a];
    const double length = d.norm();
    const Eigen::Vector3d u = d / length;
    const Eigen::Matrix3d k = axial_stiffness_N / length * (u * u.transpose());
    blocks[start[a]].value += k;
    blocks[start[b]].value += k;
    blocks[fill[a]++] = {b, -k};
    blocks[fill[b]++] = {a, -k};
  }
  for (const auto& s : supports) blocks[start[s.joint]].value += support_N_per_m * (s.direction * s.direction.transpose());

  const Eigen::Index n = 3 * static_cast<Eigen::Index>(joints);
  Eigen::SparseMatrix<double> k(n, n);
  k.reserve(static_cast<Eigen::Index>(9 * blocks.size()));
  for (std::size_t j = 0; j < joints; ++j) {
    // Rows in increasing order within a column; two members between the same joints (only in a
    // deliberately broken truss) give two blocks of one row, which are summed.
    std::sort(blocks.begin() + start[j], blocks.begin() + start[j + 1],
              [](const Block& x, const Block& y) { return x.row < y.row; });
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index col = 3 * static_cast<Eigen::Index>(j) + c;
      k.startVec(col);
      for (std::size_t i = start[j]; i < start[j + 1]; ++i) {
        Eigen::Matrix3d value = blocks[i].value;
        while (i + 1 < start[j + 1] && blocks[i + 1].row == blocks[i].row) value += blocks[++i].value;
        for (int r = 0; r < 3; ++r) k.insertBack(3 * static_cast<Eigen::Index>(blocks[i].row) + r, col) = value(r, c);
      }
    }
  }
  k.finalize();
  return k;
}

namespace {
template <typename Solver>
bool pivots_regular(const Solver& ldlt, double relative_tolerance) {
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::VectorXd d = ldlt.vectorD();
  return d.minCoeff() > relative_tolerance * d.cwiseAbs().maxCoeff();
}
}  // namespace

bool has_full_rank(const Eigen::SparseMatrix<double>& k, Elimination order, double relative_tolerance) {
  using Matrix = Eigen::SparseMatrix<double>;
  if (order == Elimination::AsNumbered)
    return pivots_regular(Eigen::SimplicialLDLT<Matrix, Eigen::Lower, Eigen::NaturalOrdering<int>>(k),
                          relative_tolerance);
  return pivots_regular(Eigen::SimplicialLDLT<Matrix>(k), relative_tolerance);
}

std::vector<int> fractal_elimination_order(const Truss& truss, int level) {
  // Key of a joint: the group it is interior to, in post-order: (last module of the group, level).
  // A module's own six edge midpoints are interior to the module (level 0); a port of level L
  // to its group; the assembly's corners to nothing (last).
  std::unordered_map<LatticePoint, std::pair<std::int64_t, int>, LatticePointHash> port_key;
  for (const Port& p : assembly_ports(level))
    port_key.emplace(p.point, std::pair{(std::int64_t{p.group} + 1) * modules_in_level(p.level) - 1, p.level});
  std::unordered_map<LatticePoint, std::int64_t, LatticePointHash> owner;  // module of a midpoint
  for (std::int64_t m = 0; m < modules_in_level(level); ++m)
    for (int s = 0; s < 4; ++s)
      for (int j = s + 1; j < 4; ++j)
        owner.emplace(submodule_centre_lattice(ModuleId{static_cast<std::int32_t>(m)}, level, s).add(j, 1), m);
  std::vector<std::pair<std::int64_t, int>> key(truss.joint_lattice.size());
  for (std::size_t i = 0; i < key.size(); ++i) {
    const LatticePoint& v = truss.joint_lattice[i];
    if (const auto o = owner.find(v); o != owner.end()) {
      key[i] = {o->second, 0};
    } else if (const auto p = port_key.find(v); p != port_key.end()) {
      key[i] = p->second;
    } else {
      key[i] = {modules_in_level(level), level + 1};
    }
  }
  std::vector<int> order(key.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  return order;
}

Truss renumbered(const Truss& truss, const std::vector<int>& order) {
  Truss out;
  out.tetrahedra = truss.tetrahedra;
  std::vector<int> new_index(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    new_index[order[i]] = static_cast<int>(i);
    out.joint_lattice.push_back(truss.joint_lattice[order[i]]);
    out.joints_m.push_back(truss.joints_m[order[i]]);
  }
  out.members.reserve(truss.members.size());
  for (const auto& [a, b] : truss.members)
    out.members.push_back({std::min(new_index[a], new_index[b]), std::max(new_index[a], new_index[b])});
  out.member_module = truss.member_module;
  return out;
}

TopologyReport truss_topology(const Truss& truss, int level) {
  TopologyReport r;
  r.level = level;
  r.tetrahedra = truss.tetrahedra;
  r.members = static_cast<int>(truss.members.size());
  r.joints = static_cast<int>(truss.joints_m.size());
  // Unit stiffness: rank does not depend on the material, and unit values keep the pivots well scaled.
  const bool counts_match = r.members + 6 == 3 * r.joints;
  if (!counts_match) return r;
  // Numbered in nested-dissection order the factor costs O(joints): at level 6 AMD ordering
  // alone took longer than the whole factorisation does in this order.
  const Truss ordered = renumbered(truss, fractal_elimination_order(truss, level));
  r.statically_determinate = has_full_rank(stiffness_matrix(ordered, 1.0, base_supports(ordered, level), 1.0),
                                           Elimination::AsNumbered);
  return r;
}

}  // namespace ftasim::assembly
