// Tests of assembly/linearization: B by hand for the Tetracopter, the hover choices, the fractal recursion and the time-constant scaling.
#include "assembly/linearization.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "assembly/assembly_mass.h"
#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"

namespace ftasim::assembly {
namespace {

constexpr double kG = 9.80665;

double rel_max_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

TEST(Linearization, TetracopterBByHandFromThePaperGeometry) {
  // PHYSICS.md 1, 1b, 2: mu = 0.1304 m, h = 0.1688 m, 0.740 kg, eta 0.38 (lower) and 0.56 (top),
  // spins +1 -1 +1 -1. Four rotors, four equations: hover is unique and, with the com on the
  // axis, all four speeds equal w0 = sqrt(m g / (k_T sum eta)).
  const double mu = 0.1304, h = 0.1688, m = 0.740, k_T = 1.716e-6, k_D = 0.014 * 1.716e-6, k_F = 2e-6;
  const double eta[4] = {0.38, 0.38, 0.38, 0.56};
  const int spin[4] = {+1, -1, +1, -1};
  const double w0 = std::sqrt(m * kG / (k_T * (3 * 0.38 + 0.56)));
  const Rotorcraft craft = assembly_rotorcraft(ModuleSpec{}, 0);
  ASSERT_NEAR(craft.mass.mass_kg, m, 1e-12);
  ASSERT_NEAR(craft.mass.com_m.head<2>().norm(), 0.0, 1e-12);  // com on the central axis
  // The geometry the hand values use: rotor k at horizontal distance mu along p_k's azimuth
  // (0, 120, 240 deg), rotor 4 on the axis h above the lower plane.
  for (int k = 0; k < 3; ++k) {
    const double az = 2.0 * std::numbers::pi * k / 3.0;
    EXPECT_NEAR(craft.rotors[k].pos_m.x(), mu * std::cos(az), 1e-12);
    EXPECT_NEAR(craft.rotors[k].pos_m.y(), mu * std::sin(az), 1e-12);
    EXPECT_NEAR(craft.rotors[3].pos_m.z() - craft.rotors[k].pos_m.z(), h, 1e-12);
  }
  const HoverLinearization lin = linearize_hover(craft);
  ASSERT_TRUE(lin.hover.feasible);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(lin.hover.speed_rad_s(j), w0, 1e-9 * w0);

  for (int j = 0; j < 4; ++j) {
    // d(dw/dt)/dw_j = 2 eta_j k_T w0 / m; no horizontal force (vertical axes).
    const double c = 2.0 * eta[j] * k_T * w0;
    EXPECT_NEAR(lin.B(kVelW, j), c / m, 1e-12 * c / m) << j;
    EXPECT_EQ(lin.B(kVelU, j), 0.0);
    EXPECT_EQ(lin.B(kVelV, j), 0.0);
    // Moment per rad/s about the com: r x (c e_z) = (y c, -x c, 0), plus the reaction
    // derivative -s (2 k_D w0 + k_F) about z. Checked as I (dOmega/dt)/dw_j, so that no hand
    // inertia is needed.
    const double az = 2.0 * std::numbers::pi * j / 3.0;
    const double x = j < 3 ? mu * std::cos(az) : 0.0, y = j < 3 ? mu * std::sin(az) : 0.0;
    const Eigen::Vector3d moment(y * c, -x * c, -spin[j] * (2.0 * k_D * w0 + k_F));
    const Eigen::Vector3d from_b = craft.mass.inertia_kgm2 * lin.B.block<3, 1>(kRateP, j);
    EXPECT_NEAR((from_b - moment).norm(), 0.0, 1e-12 * moment.norm()) << j;
  }
  // Spot values: rotor 1 (on +x) gives dMy/dw_1 = -mu c_L, with c_L = 2 (0.38) k_T w0 =
  // 2.056951e-3 N s (w0 = 1577.223 rad/s), i.e. -2.68226e-4 N m s; rotor 2 rolls with mu sin(120 deg) c_L.
  const double c_L = 2.0 * 0.38 * k_T * w0;
  EXPECT_NEAR((craft.mass.inertia_kgm2 * lin.B.block<3, 1>(kRateP, 0)).y(), -0.1304 * c_L, 1e-15);
  EXPECT_NEAR((craft.mass.inertia_kgm2 * lin.B.block<3, 1>(kRateP, 1)).x(), 0.1304 * std::sqrt(3.0) / 2 * c_L, 1e-15);
  EXPECT_NEAR(c_L * 0.1304, 2.68226e-4, 1e-9);
}

TEST(Linearization, StateMatrixIsKinematicsAndGravityWithZUp) {
  // Level attitude, at rest: A is the kinematic identities and gravity. With z up a positive
  // pitch tilts the thrust towards +x, so du/dt = +g theta; a positive roll towards -y.
  const HoverLinearization lin = linearize_hover(assembly_rotorcraft(ModuleSpec{}, 0));
  StateMatrix expected = StateMatrix::Zero();
  for (int i = 0; i < 3; ++i) {
    expected(kPosX + i, kVelU + i) = 1.0;
    expected(kRoll + i, kRateP + i) = 1.0;
  }
  expected(kVelU, kPitch) = kG;
  expected(kVelV, kRoll) = -kG;
  // The Tetracopter's spins balance at equal speeds: no net rotor momentum, no gyroscopic term.
  EXPECT_NEAR((lin.A - expected).cwiseAbs().maxCoeff(), 0.0, 1e-15);
}

TEST(Linearization, HoverChoicesAreBothExactHovers) {
  const ModuleSpec spec;
  const Rotorcraft craft = assembly_rotorcraft(spec, 1);
  const double weight = craft.mass.mass_kg * kG;
  const HoverPoint min_norm = hover_point(craft);
  const HoverPoint per_module = per_module_hover(spec, 1);
  ASSERT_TRUE(min_norm.feasible);
  ASSERT_TRUE(per_module.feasible);
  // Friction included: both are equilibria of the full rotor model.
  EXPECT_LT(min_norm.residual.cwiseAbs().maxCoeff(), 1e-12 * weight);
  EXPECT_LT(per_module.residual.cwiseAbs().maxCoeff(), 1e-12 * weight);
  // The minimum-norm one is the smaller F = w^2 (up to the friction trim, far below 1e-3).
  EXPECT_LT(min_norm.speed_rad_s.array().square().matrix().norm(),
            per_module.speed_rad_s.array().square().matrix().norm() * (1.0 + 1e-6));
  // `preferred` selects a hover: the per-module one is feasible, so asking for it returns it.
  HoverOptions options;
  for (Eigen::Index j = 0; j < per_module.speed_rad_s.size(); ++j)
    options.preferred_F.push_back(per_module.speed_rad_s(j) * per_module.speed_rad_s(j));
  const HoverPoint back = hover_point(craft, options);
  EXPECT_LT((back.speed_rad_s - per_module.speed_rad_s).cwiseAbs().maxCoeff(), 1e-9 * per_module.speed_rad_s.maxCoeff());
}

TEST(Linearization, RecursiveBEqualsDirectB) {
  const ModuleSpec spec;
  for (int level = 0; level <= 4; ++level) {
    const Rotorcraft craft = assembly_rotorcraft(spec, level);
    const HoverLinearization direct = linearize_hover_at(craft, per_module_hover(spec, level).speed_rad_s);
    const RecursiveHoverModel rec = recursive_hover_model(spec, level);
    ASSERT_EQ(rec.B.cols(), direct.B.cols());
    EXPECT_NEAR(rec.mass_kg, craft.mass.mass_kg, 1e-12 * craft.mass.mass_kg) << level;
    EXPECT_LT(rel_max_diff(rec.inertia_kgm2, craft.mass.inertia_kgm2), 1e-12) << level;
    EXPECT_LT(rel_max_diff(rec.jacobian, hover_wrench_jacobian(craft, per_module_hover(spec, level).speed_rad_s)), 1e-12)
        << level;
    EXPECT_LT(rel_max_diff(rec.B, direct.B), 1e-12) << level;
  }
}

TEST(Linearization, RotorInputBIsWrenchInputBTimesTheJacobian) {
  const Rotorcraft craft = assembly_rotorcraft(ModuleSpec{}, 2);
  const HoverLinearization lin = linearize_hover(craft);
  const WrenchJacobian d = hover_wrench_jacobian(craft, lin.hover.speed_rad_s);
  // Vertical axes: the wrench (T, Mx, My, Mz) is rows 2..5 of the Jacobian.
  const Eigen::MatrixXd e = d.bottomRows<4>();
  const Eigen::MatrixXd bw = hover_wrench_input_matrix(craft.mass.mass_kg, craft.mass.inertia_kgm2) * e;
  EXPECT_LT(rel_max_diff(bw, lin.B), 1e-13);
}

// PHYSICS.md 4: "an n-assembly behaves like the module with its time constant multiplied by 2^n".
// All levels with the latch on, so that every level is made of the same module (mass m0,
// inertia I0 about its com, circumradius r), and the per-module hover (equal speeds w0).
//
// From the generation rule, I_{n+1} = 4 I_n + m_n (2^n r)^2 (4 - 4/3) 1, so
//   I_n = 4^n [I0 + k (4^n - 1) 1],  k = (2/9) m0 r^2.
// (a) The paper's reading: every module gets the module's own commands (broadcast). Rotor k of
//     every module then adds up to 4^n times the module's torque about its com (the module coms
//     average to the assembly's), so the angular acceleration per input is
//     [I0 + k (4^n - 1)]^-1 M0 and tau_n / tau_0 = sqrt((I0 + k (4^n - 1)) / I0) per axis:
//     (tau_{n+1} / tau_n)^2 = 4 - 3 (I0 - k) / (I0 + k (4^n - 1)) -> 4. The factor 2 per level is
//     exact only if I0 = k (a module whose mass sits like the fractal's limit); with I0 < k it is
//     above 2 and falls to 2 as 4^-n.
// (b) Every rotor commanded on its own (the allocator): the roll authority is
//     dw sum_j |y_j| c_j, c_j = 2 eta_j k_T w0. Module centres have y = r_a s K, s = sqrt(2/3),
//     K = sum_l 2^(l+1) e_l with e_l in {0, +1, -1, 0} (digits 0..3), so K = 0 for exactly 2^n
//     modules and |K| >= 2 otherwise; the lower rotors sit at y' = 0, +-mu sqrt(3)/2, less than
//     2 r_a s, so |Y + y'| = |Y| + sign(Y) y' and the y' cancel (sum_k c_k y'_k = 0). Hence
//     sum_j |y_j| c_j = C r_a s sum_m |K_m| + 2^n c_L mu sqrt(3), C = sum_k c_k, and
//     sum_m |K_m| = 2 A_n with A_{n+1} = 2 A_n + 2 8^n, i.e. A_n = 2^n (4^n - 1) / 3. The authority
//     grows as 8^n against the inertia's 16^n: the time constant grows as 2^(n/2), a factor
//     sqrt(2) per level, because a centrally allocated assembly uses its whole span as lever arm.
struct Scaling {
  double broadcast_tau_s;    // sqrt(1 / roll acceleration) for the module's roll input broadcast
  double allocated_tau_s;    // sqrt(1 / largest roll acceleration), every rotor by dw
};

TEST(Linearization, TimeConstantScalesAsDerivedFromTheGenerationRule) {
  ModuleSpec spec;
  spec.latch.mode = LatchMode::On;
  const Rotorcraft module = assembly_rotorcraft(spec, 0);
  const HoverPoint module_hover = hover_point(module);
  const double w0 = module_hover.speed_rad_s(0);
  const double dw = std::min(w0 - spec.rotor.speed_min_rad_s, spec.rotor.speed_max_rad_s - w0);
  const double m0 = module.mass.mass_kg;
  const Eigen::Matrix3d I0 = module.mass.inertia_kgm2;
  const ModuleGeometry geometry = module_geometry(spec);
  const double r = geometry.module_circumradius_m, r_a = geometry.submodule_circumradius_m;
  const double k = 2.0 / 9.0 * m0 * r * r;
  const double mu = spec.geometry.rotor_radial_m, s = std::sqrt(2.0 / 3.0);
  const double k_T = spec.rotor.k_thrust_N_per_rad2s2;
  const double c_L = 2.0 * 0.38 * k_T * w0, C = 2.0 * k_T * w0 * (3 * 0.38 + 0.56);

  // Premises of the derivation, checked rather than assumed.
  for (int j = 1; j < 4; ++j) ASSERT_NEAR(module_hover.speed_rad_s(j), w0, 1e-9 * w0);
  ASSERT_LT(std::abs(module.mass.com_m.y()), 1e-12);
  ASSERT_LT(mu * std::sqrt(3.0) / 2, 2 * r_a * s);
  ASSERT_LT(I0(0, 0), k);  // the module's roll inertia is below the fractal limit

  // Module roll input: rotors 2 and 3 (y = +-mu sqrt(3)/2) in opposition.
  const Eigen::Vector4d roll_input(0.0, 1.0, -1.0, 0.0);
  std::vector<Scaling> model, derived;
  for (int n = 0; n <= 3; ++n) {
    const Rotorcraft craft = assembly_rotorcraft(spec, n);
    const HoverLinearization lin = linearize_hover_at(craft, per_module_hover(spec, n).speed_rad_s);
    const Eigen::Matrix3d& I = craft.mass.inertia_kgm2;
    ASSERT_LT(std::abs(I(0, 1)) + std::abs(I(0, 2)) + std::abs(I(1, 2)), 1e-12 * I(0, 0));  // diagonal
    // From the linear model: broadcast = sum over modules of each module-rotor column.
    Eigen::Vector3d broadcast = Eigen::Vector3d::Zero();
    for (Eigen::Index j = 0; j < lin.B.cols(); ++j) broadcast += roll_input(j % 4) * lin.B.block<3, 1>(kRateP, j);
    const double allocated = dw * lin.B.row(kRateP).cwiseAbs().sum();
    model.push_back({1.0 / std::sqrt(std::abs(broadcast.x()) * dw), 1.0 / std::sqrt(allocated)});

    // From the closed forms above.
    const double four_n = std::pow(4.0, n), two_n = std::pow(2.0, n);
    const Eigen::Matrix3d I_closed = four_n * (I0 + k * (four_n - 1.0) * Eigen::Matrix3d::Identity());
    EXPECT_LT(rel_max_diff(I, I_closed), 1e-12) << n;
    const Eigen::Vector3d M0 = (hover_wrench_jacobian(module, module_hover.speed_rad_s).bottomRows<3>() * roll_input);
    const Eigen::Vector3d alpha = (I0 + k * (four_n - 1.0) * Eigen::Matrix3d::Identity()).inverse() * M0;
    const double A_n = two_n * (four_n - 1.0) / 3.0;
    const double roll_authority = dw * (2.0 * C * r_a * s * A_n + two_n * c_L * mu * std::sqrt(3.0));
    derived.push_back({1.0 / std::sqrt(std::abs(alpha.x()) * dw), std::sqrt(I_closed(0, 0) / roll_authority)});
    EXPECT_NEAR(model[n].broadcast_tau_s, derived[n].broadcast_tau_s, 1e-9 * derived[n].broadcast_tau_s) << n;
    EXPECT_NEAR(model[n].allocated_tau_s, derived[n].allocated_tau_s, 1e-9 * derived[n].allocated_tau_s) << n;
  }
  // (a): tau_n / tau_0 = sqrt(1 + (k / I0_xx)(4^n - 1)) (roll axis, I diagonal), so each level's
  // factor is above 2 and falls towards 2.
  for (int n = 1; n <= 3; ++n) {
    const double factor = model[n].broadcast_tau_s / model[n - 1].broadcast_tau_s;
    const double expected = std::sqrt(4.0 - 3.0 * (I0(0, 0) - k) / (I0(0, 0) + k * (std::pow(4.0, n - 1) - 1.0)));
    EXPECT_NEAR(factor, expected, 1e-9) << n;
    EXPECT_GT(factor, 2.0);
    if (n > 1) {
      EXPECT_LT(factor, model[n - 1].broadcast_tau_s / model[n - 2].broadcast_tau_s);
    }
  }
  // (b): the closed form's factor per level tends to sqrt(2) (16^n inertia over 8^n authority).
  const auto allocated_tau = [&](int n) {
    const double four_n = std::pow(4.0, n), two_n = std::pow(2.0, n);
    const double A_n = two_n * (four_n - 1.0) / 3.0;
    return std::sqrt(four_n * (I0(0, 0) + k * (four_n - 1.0)) /
                     (dw * (2.0 * C * r_a * s * A_n + two_n * c_L * mu * std::sqrt(3.0))));
  };
  EXPECT_NEAR(allocated_tau(21) / allocated_tau(20), std::sqrt(2.0), 1e-4);
  for (int n = 0; n <= 3; ++n)
    std::printf("level %d: tau broadcast %.5f s (x%.4f of level 0), tau allocated %.5f s (x%.4f)\n", n,
                model[n].broadcast_tau_s, model[n].broadcast_tau_s / model[0].broadcast_tau_s, model[n].allocated_tau_s,
                model[n].allocated_tau_s / model[0].allocated_tau_s);
}

}  // namespace
}  // namespace ftasim::assembly
