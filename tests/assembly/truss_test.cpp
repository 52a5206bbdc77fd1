// Tests of assembly/truss: counts against the recursion of the fractal, stiffness against rigid motions, and determinacy.
#include "assembly/truss.h"

#include <cmath>
#include <map>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace ftasim::assembly {
namespace {

constexpr double kEdge = 0.24455;

// A Sierpinski tetrahedron of depth k (k = n + 1 for an n-assembly at the submodule level) has
// 4^k tetrahedra sharing vertices but no edges: 6 * 4^k members; merging four copies joins six
// vertex pairs, so V_k = 4 V_(k-1) - 6 with V_0 = 4, i.e. V_k = 2 * 4^k + 2.
TEST(Truss, CountsFollowTheRecursion) {
  for (int n = 0; n <= 5; ++n) {
    const Truss t = assembly_truss(kEdge, n);
    const long long four_k = std::llround(std::pow(4.0, n + 1));
    EXPECT_EQ(t.tetrahedra, four_k);
    EXPECT_EQ(static_cast<long long>(t.members.size()), 6 * four_k);
    EXPECT_EQ(static_cast<long long>(t.joints_m.size()), 2 * four_k + 2);
  }
  EXPECT_EQ(assembly_truss(kEdge, 0).joints_m.size(), 10u);  // the Tetracopter's ten vertices
}

TEST(Truss, EveryMemberIsASubmoduleEdgeAndNoEdgeRepeats) {
  const Truss t = assembly_truss(kEdge, 3);
  std::map<std::array<int, 2>, int> seen;
  std::vector<int> members_at(t.joints_m.size(), 0);
  for (const auto& m : t.members) {
    EXPECT_NEAR((t.joints_m[m[0]] - t.joints_m[m[1]]).norm(), kEdge, 1e-12);
    EXPECT_EQ(++seen[m], 1);
    ++members_at[m[0]];
    ++members_at[m[1]];
  }
  // A joint belongs to one tetrahedron (3 members) or is shared by two (6 members).
  for (const int c : members_at) EXPECT_TRUE(c == 3 || c == 6) << c;
}

TEST(Truss, StiffnessOfOneBarIsTheClosedForm) {
  Truss t;
  t.joints_m = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 4, 0)};
  t.members = {{0, 1}};
  const Eigen::MatrixXd k = Eigen::MatrixXd(stiffness_matrix(t, 10.0, {}, 0.0));
  const Eigen::Vector3d u(0.6, 0.8, 0.0);
  const Eigen::Matrix3d block = 10.0 / 5.0 * u * u.transpose();
  EXPECT_LT((k.block<3, 3>(0, 0) - block).norm(), 1e-14);
  EXPECT_LT((k.block<3, 3>(0, 3) + block).norm(), 1e-14);
  EXPECT_LT((k.block<3, 3>(3, 3) - block).norm(), 1e-14);
}

TEST(Truss, RigidMotionsStoreNoEnergy) {
  const Truss t = assembly_truss(kEdge, 2);
  const Eigen::SparseMatrix<double> k = stiffness_matrix(t, 1e5, {}, 0.0);
  Eigen::VectorXd translation(k.rows()), rotation(k.rows());
  const Eigen::Vector3d v(0.3, -0.2, 0.7), w(0.1, 0.5, -0.4);
  for (std::size_t j = 0; j < t.joints_m.size(); ++j) {
    translation.segment<3>(3 * j) = v;
    rotation.segment<3>(3 * j) = w.cross(t.joints_m[j]);  // infinitesimal rotation
  }
  // Zero up to rounding, against the size of k times the size of the motion.
  EXPECT_LT((k * translation).norm(), 1e-12 * k.norm() * translation.norm());
  EXPECT_LT((k * rotation).norm(), 1e-12 * k.norm() * rotation.norm());
  EXPECT_LT((Eigen::MatrixXd(k) - Eigen::MatrixXd(k.transpose())).norm(), 1e-9);
}

TEST(Truss, EveryLevelIsStaticallyDeterminate) {
  for (int n = 0; n <= 4; ++n) {
    const TopologyReport r = truss_topology(assembly_truss(kEdge, n), n);
    EXPECT_EQ(r.members + 6, 3 * r.joints);
    EXPECT_TRUE(r.statically_determinate) << "level " << n;
  }
}

TEST(Truss, AMissingMemberIsAMechanism) {
  Truss t = assembly_truss(kEdge, 2);
  t.members.erase(t.members.begin() + 40);
  EXPECT_FALSE(truss_topology(t, 2).statically_determinate);
  // Counts alone do not decide it: put a redundant member (a duplicate) back.
  const Truss full = assembly_truss(kEdge, 2);
  t.members.push_back(full.members[0]);
  ASSERT_EQ(t.members.size(), full.members.size());
  EXPECT_FALSE(truss_topology(t, 2).statically_determinate);
  EXPECT_FALSE(has_full_rank(stiffness_matrix(t, 1.0, base_supports(t, 2), 1.0)));
}

TEST(Truss, SupportsAreSixAtTheBaseCorners) {
  const Truss t = assembly_truss(kEdge, 1);
  const auto s = base_supports(t, 1);
  ASSERT_EQ(s.size(), 6u);
  const double base_z = t.joints_m[s[0].joint].z();
  for (const auto& x : s) {
    EXPECT_NEAR(t.joints_m[x.joint].z(), base_z, 1e-12);
    EXPECT_NEAR(x.direction.norm(), 1.0, 1e-15);
  }
  // Fewer restraints leave a rigid-body motion free.
  const auto few = std::vector<Support>(s.begin(), s.end() - 1);
  EXPECT_FALSE(has_full_rank(stiffness_matrix(t, 1.0, few, 1.0)));
}

}  // namespace
}  // namespace ftasim::assembly
