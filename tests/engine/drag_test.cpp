// Tests of engine/drag: one module against PHYSICS.md's body drag, and an assembly's rotation drag by hand.
#include "engine/drag.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace ftasim::engine {
namespace {

TEST(Drag, OneModuleAtItsComIsThePerAxisQuadraticDrag) {
  const assembly::DragSpec drag;
  const std::vector<Eigen::Vector3d> at_com{Eigen::Vector3d::Zero()};
  const Eigen::Vector3d u(2.0, -1.0, 0.5), omega(3.0, -2.0, 1.0);
  const Wrench w = body_drag(at_com, drag, u, omega);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(w.force_B[i], -drag.linear_N_per_m2s2[i] * u[i] * std::abs(u[i]), 1e-15);
    EXPECT_NEAR(w.torque_B[i], -drag.angular_Nm_per_rad2s2[i] * omega[i] * std::abs(omega[i]), 1e-15);
  }
}

TEST(Drag, SpinningPairFeelsTheOuterModulesDrag) {
  // Two modules at +-1 m on x, turning at 2 rad/s about z: each sees 2 m/s across, the forces
  // cancel and their moments add: 2 * 1 m * k * 4 (m/s)^2, against the spin.
  const assembly::DragSpec drag;
  const std::vector<Eigen::Vector3d> pair{{1, 0, 0}, {-1, 0, 0}};
  const Wrench w = body_drag(pair, drag, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2.0));
  EXPECT_LT(w.force_B.norm(), 1e-15);
  const double k = drag.linear_N_per_m2s2[1], k_rot = drag.angular_Nm_per_rad2s2[2];
  EXPECT_NEAR(w.torque_B.z(), -2.0 * 1.0 * k * 4.0 - 2.0 * k_rot * 4.0, 1e-12);
}

}  // namespace
}  // namespace ftasim::engine
