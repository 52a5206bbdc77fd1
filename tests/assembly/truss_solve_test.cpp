// Tests of assembly/truss_solve: a tetrahedron against its hand calculation, equilibrium at every joint, forces independent of stiffness and order, the square equilibrium matrix solved directly, mechanisms refused.
#include "assembly/truss_solve.h"

#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace ftasim::assembly {
namespace {

constexpr double kEdge = 0.24455;
constexpr double kEA = 1.9e6;  // N: the default carbon tube's E A, about

// One regular tetrahedron of edge a standing on its base (joints 0..2 at z = 0, apex 3), the
// 3-2-1 support at the base.
Truss tetrahedron(double a) {
  Truss t;
  const double r = a / std::sqrt(3.0);  // the base's circumradius
  for (int i = 0; i < 3; ++i) {
    const double phi = 2.0 * M_PI * i / 3.0;
    t.joints_m.push_back(Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 0.0));
  }
  t.joints_m.push_back(Eigen::Vector3d(0, 0, a * std::sqrt(2.0 / 3.0)));
  t.joint_lattice.resize(4);
  t.members = {{0, 1}, {0, 2}, {1, 2}, {0, 3}, {1, 3}, {2, 3}};
  t.tetrahedra = 1;
  return t;
}
std::vector<Support> three_two_one(const Truss& t, int a, int b, int c) {
  const Eigen::Vector3d edge = (t.joints_m[b] - t.joints_m[a]).normalized();
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(edge).normalized();
  return {{a, Eigen::Vector3d::UnitX()}, {a, Eigen::Vector3d::UnitY()}, {a, Eigen::Vector3d::UnitZ()},
          {b, across},                  {b, Eigen::Vector3d::UnitZ()}, {c, Eigen::Vector3d::UnitZ()}};
}

// Every joint: load + reaction + the members' pulls (tension pulls towards the other end) = 0.
double worst_imbalance(const Truss& t, const std::vector<Eigen::Vector3d>& load, const TrussSolution& s, double& scale) {
  std::vector<Eigen::Vector3d> sum(t.joints_m.size(), Eigen::Vector3d::Zero());
  scale = 0.0;
  for (std::size_t j = 0; j < sum.size(); ++j) {
    sum[j] = load[j] + s.support_reaction_N[j];
    scale = std::max({scale, load[j].norm(), s.support_reaction_N[j].norm()});
  }
  for (std::size_t m = 0; m < t.members.size(); ++m) {
    const auto [a, b] = t.members[m];
    const Eigen::Vector3d u = (t.joints_m[b] - t.joints_m[a]).normalized();
    sum[a] += s.axial_force_N[m] * u;
    sum[b] -= s.axial_force_N[m] * u;
    scale = std::max(scale, std::abs(s.axial_force_N[m]));
  }
  double worst = 0.0;
  for (const auto& v : sum) worst = std::max(worst, v.norm());
  return worst;
}

// A vertical load P down at the apex: each inclined member carries P / (3 cos t) in compression
// (t its angle from the vertical, cos t = sqrt(2/3)); at each base joint its outward horizontal
// part P tan t / 3 = P / (3 sqrt 2) is held by the two base members at 30 degrees to it, each in
// tension P / (3 sqrt 6). The supports carry P / 3 up at each base joint.
TEST(TrussSolve, ATetrahedronUnderAnApexLoadAsByHand) {
  const Truss t = tetrahedron(kEdge);
  const TrussSolver solver(t, kEA, three_two_one(t, 0, 1, 2));
  const double P = 100.0;
  std::vector<Eigen::Vector3d> load(4, Eigen::Vector3d::Zero());
  load[3] = Eigen::Vector3d(0, 0, -P);
  const TrussSolution s = solver.solve(load);
  for (int m = 0; m < 3; ++m) EXPECT_NEAR(s.axial_force_N[m], P / (3.0 * std::sqrt(6.0)), 1e-9 * P) << m;
  for (int m = 3; m < 6; ++m) EXPECT_NEAR(s.axial_force_N[m], -P / (3.0 * std::sqrt(2.0 / 3.0)), 1e-9 * P) << m;
  for (int j = 0; j < 3; ++j) EXPECT_LT((s.support_reaction_N[j] - Eigen::Vector3d(0, 0, P / 3.0)).norm(), 1e-9 * P) << j;
  EXPECT_EQ(s.support_reaction_N[3], Eigen::Vector3d::Zero());
  // The apex sinks by the virtual-work sum over the members, N_i (N_i / P) L / EA: three base
  // members at P / (3 sqrt 6) and three struts at P / (3 sqrt(2/3)) give (1/18 + 1/2) P L / EA.
  EXPECT_NEAR(-s.displacement_m[3].z(), (1.0 / 18.0 + 0.5) * P * kEdge / kEA, 1e-5 * P * kEdge / kEA);
}

std::vector<Eigen::Vector3d> random_loads(std::size_t joints, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  std::vector<Eigen::Vector3d> out(joints);
  for (auto& v : out) v = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return out;
}

// The assembly's truss on its base under random joint loads: every joint in equilibrium to 1e-9
// of the largest force; the same forces whatever the stiffness (statically determinate) and
// whatever the elimination order; displacements inversely proportional to the stiffness.
TEST(TrussSolve, AssembliesAreInEquilibriumAtEveryJointWhateverTheStiffnessAndOrder) {
  for (int level = 0; level <= 3; ++level) {
    const Truss t = assembly_truss(kEdge, level);
    const std::vector<Support> supports = base_supports(t, level);
    const std::vector<Eigen::Vector3d> load = random_loads(t.joints_m.size(), 7u + static_cast<unsigned>(level));
    const TrussSolution s = TrussSolver(t, kEA, supports, fractal_elimination_order(t, level)).solve(load);
    double scale = 0.0;
    const double imbalance = worst_imbalance(t, load, s, scale);
    EXPECT_LT(imbalance, 1e-9 * scale) << "level " << level;
    const TrussSolution stiff = TrussSolver(t, 10.0 * kEA, supports).solve(load);
    for (std::size_t m = 0; m < t.members.size(); ++m)
      ASSERT_NEAR(stiff.axial_force_N[m], s.axial_force_N[m], 1e-9 * scale) << "level " << level << " member " << m;
    for (std::size_t j = 0; j < t.joints_m.size(); ++j)
      ASSERT_LT((10.0 * stiff.displacement_m[j] - s.displacement_m[j]).norm(), 1e-6 * s.displacement_m[j].norm() + 1e-15);
  }
}

// The square equilibrium matrix (a row per joint coordinate, a column per member and per support
// restraint) solved directly, without stiffness: the same member forces and reactions.
TEST(TrussSolve, TheSameForcesAsTheEquilibriumMatrixSolvedDirectly) {
  for (int level = 0; level <= 1; ++level) {
    const Truss t = assembly_truss(kEdge, level);
    const std::vector<Support> supports = base_supports(t, level);
    const std::size_t J = t.joints_m.size(), M = t.members.size();
    ASSERT_EQ(3 * J, M + supports.size());
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * J, 3 * J);
    for (std::size_t m = 0; m < M; ++m) {
      const auto [a, b] = t.members[m];
      const Eigen::Vector3d u = (t.joints_m[b] - t.joints_m[a]).normalized();
      A.block<3, 1>(3 * a, m) += u;
      A.block<3, 1>(3 * b, m) -= u;
    }
    for (std::size_t k = 0; k < supports.size(); ++k) A.block<3, 1>(3 * supports[k].joint, M + k) += supports[k].direction;
    const std::vector<Eigen::Vector3d> load = random_loads(J, 11u);
    Eigen::VectorXd f(3 * J);
    for (std::size_t j = 0; j < J; ++j) f.segment<3>(3 * j) = -load[j];
    const Eigen::VectorXd x = A.fullPivLu().solve(f);
    const TrussSolution s = TrussSolver(t, kEA, supports).solve(load);
    double scale = x.cwiseAbs().maxCoeff();
    for (std::size_t m = 0; m < M; ++m) EXPECT_NEAR(s.axial_force_N[m], x[m], 1e-9 * scale) << "level " << level << " member " << m;
    std::vector<Eigen::Vector3d> reaction(J, Eigen::Vector3d::Zero());
    for (std::size_t k = 0; k < supports.size(); ++k) reaction[supports[k].joint] += x[M + k] * supports[k].direction;
    for (std::size_t j = 0; j < J; ++j) EXPECT_LT((s.support_reaction_N[j] - reaction[j]).norm(), 1e-9 * scale) << j;
  }
}

// A missing member leaves a mechanism; five restraints leave a rigid motion: one line each.
TEST(TrussSolve, AMechanismOrTooFewSupportsIsAnErrorNeverANumber) {
  Truss t = assembly_truss(kEdge, 1);
  const std::vector<Support> supports = base_supports(t, 1);
  Truss cut = t;
  cut.members.erase(cut.members.begin() + 5);
  try {
    TrussSolver solver(cut, kEA, base_supports(cut, 1));
    FAIL() << "a truss missing a member was solved";
  } catch (const TrussError& e) {
    EXPECT_NE(std::string(e.what()).find("mechanism"), std::string::npos) << e.what();
  }
  std::vector<Support> five(supports.begin(), supports.end() - 1);
  EXPECT_THROW(TrussSolver(t, kEA, five), TrussError);
  EXPECT_THROW(TrussSolver(t, 0.0, supports), TrussError);
  EXPECT_THROW(TrussSolver(t, kEA, supports).solve(std::vector<Eigen::Vector3d>(3)), TrussError);
}

}  // namespace
}  // namespace ftasim::assembly
