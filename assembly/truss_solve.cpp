// The truss's static solve: the supported stiffness factored once (LDL^T, in the given elimination order), member forces from the displacements.
#include "assembly/truss_solve.h"

#include <algorithm>
#include <numeric>

#include <fmt/core.h>

namespace ftasim::assembly {

namespace {
// Supports as springs this much stiffer than the stiffest member (see TrussSolver).
constexpr double kSupportStiffnessRatio = 1e6;
// A pivot below this share of the largest is a zero one: the supported truss is singular (as
// has_full_rank decides).
constexpr double kPivotTolerance = 1e-9;
}  // namespace

TrussSolver::TrussSolver(const Truss& truss, double axial_stiffness_N, const std::vector<Support>& supports,
                         const std::vector<int>& order)
    : truss_(truss), axial_stiffness_N_(axial_stiffness_N), supports_(supports) {
  if (!(axial_stiffness_N > 0.0)) throw TrussError(fmt::format("member stiffness EA {} N: it must be positive", axial_stiffness_N));
  const std::size_t joints = truss.joints_m.size();
  if (joints == 0 || truss.members.empty()) throw TrussError("a truss without joints or members carries nothing");
  double shortest_m = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : truss.members) shortest_m = std::min(shortest_m, (truss.joints_m[b] - truss.joints_m[a]).norm());
  if (!(shortest_m > 0.0)) throw TrussError("a member joins a joint to itself (zero length)");
  support_N_per_m_ = kSupportStiffnessRatio * axial_stiffness_N / shortest_m;
  for (const Support& s : supports)
    if (s.joint < 0 || s.joint >= static_cast<int>(joints)) throw TrussError(fmt::format("a support names joint {}, not in the truss", s.joint));

  std::vector<int> joint_order = order;
  if (joint_order.empty()) {
    joint_order.resize(joints);
    std::iota(joint_order.begin(), joint_order.end(), 0);
  }
  if (joint_order.size() != joints) throw TrussError("the elimination order does not number every joint once");
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(joints);
  permutation_.resize(n);
  std::vector<char> seen(joints, 0);
  for (std::size_t i = 0; i < joints; ++i) {
    const int j = joint_order[i];
    if (j < 0 || j >= static_cast<int>(joints) || seen[static_cast<std::size_t>(j)])
      throw TrussError("the elimination order does not number every joint once");
    seen[static_cast<std::size_t>(j)] = 1;
    for (int c = 0; c < 3; ++c) permutation_.indices()[3 * j + c] = static_cast<int>(3 * i + c);
  }
  const Eigen::SparseMatrix<double> k = stiffness_matrix(truss, axial_stiffness_N, supports, support_N_per_m_);
  const Eigen::SparseMatrix<double> ordered = permutation_ * k * permutation_.transpose();
  factor_.compute(ordered);
  if (factor_.info() != Eigen::Success)
    throw TrussError("the truss cannot be solved as supported: its stiffness matrix did not factor (a mechanism)");
  const Eigen::VectorXd d = factor_.vectorD();
  const Eigen::Index weakest = [&] {
    Eigen::Index i = 0;
    d.minCoeff(&i);
    return i;
  }();
  if (!(d.minCoeff() > kPivotTolerance * d.cwiseAbs().maxCoeff())) {
    // The dof with the zero pivot, in the truss's own numbering, to say where it gives.
    const int dof = static_cast<int>(std::find(permutation_.indices().data(), permutation_.indices().data() + n, weakest) -
                                     permutation_.indices().data());
    throw TrussError(fmt::format("the truss is a mechanism as supported: joint {} can move along {} without stretching "
                                 "a member ({} members, {} joints, {} support restraints)",
                                 dof / 3, "xyz"[dof % 3], truss.members.size(), joints, supports.size()));
  }
}

TrussSolution TrussSolver::solve(const std::vector<Eigen::Vector3d>& joint_load_N) const {
  const std::size_t joints = truss_.joints_m.size();
  if (joint_load_N.size() != joints) throw TrussError(fmt::format("{} joint loads for {} joints", joint_load_N.size(), joints));
  Eigen::VectorXd f(3 * static_cast<Eigen::Index>(joints));
  for (std::size_t j = 0; j < joints; ++j) f.segment<3>(3 * static_cast<Eigen::Index>(j)) = joint_load_N[j];
  const Eigen::VectorXd u = permutation_.transpose() * factor_.solve(permutation_ * f);
  TrussSolution out;
  out.displacement_m.resize(joints);
  for (std::size_t j = 0; j < joints; ++j) out.displacement_m[j] = u.segment<3>(3 * static_cast<Eigen::Index>(j));
  out.axial_force_N.reserve(truss_.members.size());
  for (const auto& [a, b] : truss_.members) {
    const Eigen::Vector3d d = truss_.joints_m[static_cast<std::size_t>(b)] - truss_.joints_m[static_cast<std::size_t>(a)];
    const double length = d.norm();
    const double stretch_m = (d / length).dot(out.displacement_m[static_cast<std::size_t>(b)] - out.displacement_m[static_cast<std::size_t>(a)]);
    out.axial_force_N.push_back(axial_stiffness_N_ / length * stretch_m);
  }
  out.support_reaction_N.assign(joints, Eigen::Vector3d::Zero());
  for (const Support& s : supports_)
    out.support_reaction_N[static_cast<std::size_t>(s.joint)] -=
        support_N_per_m_ * s.direction.dot(out.displacement_m[static_cast<std::size_t>(s.joint)]) * s.direction;
  return out;
}

}  // namespace ftasim::assembly
