// The truss's static solve: joint loads in, every member's axial force, the support reactions and the joint displacements out, from one kept LDL^T factor.
#pragma once

#include <stdexcept>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "assembly/truss.h"

namespace ftasim::assembly {

// A truss that cannot carry loads as supported: a mechanism (a joint or a part free to move
// without stretching a member) or a singular support set. One line, never a number.
class TrussError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrussSolution {
  std::vector<double> axial_force_N;              // per member, tension positive
  std::vector<Eigen::Vector3d> displacement_m;    // per joint
  std::vector<Eigen::Vector3d> support_reaction_N;  // per joint: what the supports apply (zero where none)
};

// The linear static truss: members of axial stiffness EA / L, pin joints, the supports as springs
// along their directions a million times stiffer than the stiffest member (a support joint then
// moves a millionth of what a member stretches under the same force; with a statically determinate
// truss the member forces and reactions do not depend on the stiffnesses at all). The stiffness
// matrix is factored once, in `order` (fractal_elimination_order for an assembly: the factor stays
// as sparse as the truss) or AMD's when none is given, and kept: each solve changes only the
// right-hand side.
class TrussSolver {
 public:
  // Throws TrussError when the supported truss is singular (a pivot of the factor below 1e-9 of
  // the largest).
  TrussSolver(const Truss& truss, double axial_stiffness_N, const std::vector<Support>& supports,
              const std::vector<int>& order = {});

  // Joint loads (per joint, N) -> the solution. Every joint is in equilibrium: its load, its
  // members' pulls (tension pulls a joint towards the member's other end) and its reaction sum to
  // zero to rounding.
  TrussSolution solve(const std::vector<Eigen::Vector3d>& joint_load_N) const;

  const Truss& truss() const { return truss_; }
  double support_stiffness_N_per_m() const { return support_N_per_m_; }

 private:
  Truss truss_;
  double axial_stiffness_N_ = 0.0;
  std::vector<Support> supports_;
  double support_N_per_m_ = 0.0;
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> permutation_;  // dof i -> its place in the factor
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> factor_;
};

}  // namespace ftasim::assembly
