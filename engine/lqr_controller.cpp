// LQR on the wrench-input hover model: Hamiltonian Schur solution of the CARE, Newton-Kleinman polish, heading-frame error state.
#include "engine/lqr_controller.h"
#include "assembly/gravity.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

namespace ftasim::engine {

namespace {

using assembly::kGravity_m_s2;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr int kNewtonSteps = 4;

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

// Swaps the adjacent eigenvalues T(k,k), T(k+1,k+1) of an upper-triangular T by a unitary Z acting
// on rows and columns k, k+1 (T <- Z^H T Z, U <- U Z). Z's first column is the eigenvector of
// the 2x2 block for T(k+1,k+1): (T(k,k+1), T(k+1,k+1) - T(k,k)).
void swap_adjacent(MatrixXcd& T, MatrixXcd& U, Index k) {
  Eigen::Vector2cd x(T(k, k + 1), T(k + 1, k + 1) - T(k, k));
  const double norm = x.norm();
  if (norm == 0.0) return;  // equal eigenvalues and a diagonal block: nothing to swap
  x /= norm;
  Eigen::Matrix2cd Z;
  Z.col(0) = x;
  Z.col(1) = Eigen::Vector2cd(-std::conj(x(1)), std::conj(x(0)));
  T.middleRows(k, 2) = (Z.adjoint() * T.middleRows(k, 2)).eval();
  T.middleCols(k, 2) = (T.middleCols(k, 2) * Z).eval();
  U.middleCols(k, 2) = (U.middleCols(k, 2) * Z).eval();
  T(k + 1, k) = 0.0;
}

// X with Ak^T X + X Ak + C = 0 (Ak Hurwitz), from vec(Ak^T X + X Ak) = (1 (x) Ak^T + Ak^T (x) 1) vec X.
MatrixXd solve_lyapunov(const MatrixXd& Ak, const MatrixXd& C) {
  const Index n = Ak.rows();
  MatrixXd L = MatrixXd::Zero(n * n, n * n);
  const MatrixXd At = Ak.transpose();
  for (Index j = 0; j < n; ++j) {
    L.block(j * n, j * n, n, n) += At;                               // (1 (x) Ak^T)
    for (Index i = 0; i < n; ++i) L.block(i * n, j * n, n, n).diagonal().array() += At(i, j);  // (Ak^T (x) 1)
  }
  const Eigen::VectorXd x = L.partialPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(C.data(), n * n));
  MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

double care_residual(const MatrixXd& A, const MatrixXd& G, const MatrixXd& Q, const MatrixXd& P) {
  return (A.transpose() * P + P * A - P * G * P + Q).norm();
}

Eigen::Matrix3d yaw_rotation(double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Z-Y-X Euler angles (roll, pitch, yaw) of a rotation.
Eigen::Vector3d euler_zyx(const Eigen::Matrix3d& R) {
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
                         std::atan2(R(1, 0), R(0, 0)));
}

}  // namespace

MatrixXd solve_care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R) {
  const Index n = A.rows();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != B.cols() || R.cols() != B.cols())
    throw std::invalid_argument("solve_care: inconsistent matrix sizes");
  const Eigen::LLT<MatrixXd> r_llt(R);
  if (r_llt.info() != Eigen::Success) throw std::invalid_argument("solve_care: R is not positive definite");
  const MatrixXd G = B * r_llt.solve(B.transpose());

  MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();
  const Eigen::ComplexSchur<MatrixXcd> schur(H.cast<std::complex<double>>());
  if (schur.info() != Eigen::Success) throw std::invalid_argument("solve_care: Schur form did not converge");
  MatrixXcd T = schur.matrixT(), U = schur.matrixU();
  // Bubble the stable eigenvalues (Re < 0) to the top left; the Hamiltonian's spectrum is
  // symmetric about the imaginary axis, so exactly n of them when none lies on it.
  for (bool swapped = true; swapped;) {
    swapped = false;
    for (Index k = 0; k + 1 < 2 * n; ++k) {
      if (T(k, k).real() >= 0.0 && T(k + 1, k + 1).real() < 0.0) {
        swap_adjacent(T, U, k);
        swapped = true;
      }
    }
  }
  const double scale = std::max(H.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  for (Index k = 0; k < 2 * n; ++k) {
    const bool stable = T(k, k).real() < -1e-12 * scale;
    if (stable != (k < n))
      throw std::invalid_argument("solve_care: no stabilising solution (Hamiltonian eigenvalue on the imaginary axis)");
  }
  const MatrixXcd U11 = U.topLeftCorner(n, n), U21 = U.bottomLeftCorner(n, n);
  // A singular U11 means the stable subspace is not a graph over the state: (A, B) has an
  // unstable mode that no input reaches.
  const Eigen::FullPivLU<MatrixXcd> lu(U11.transpose());
  if (!lu.isInvertible() || lu.rcond() < 1e-12)
    throw std::invalid_argument("solve_care: no stabilising solution ((A, B) not stabilisable)");
  MatrixXd P = lu.solve(U21.transpose()).transpose().real();
  P = 0.5 * (P + P.transpose());

  // Newton-Kleinman from the Schur solution (its gain is stabilising): each step solves
  // (A - B K)^T P + P (A - B K) + Q + K^T R K = 0 with K = R^-1 B^T P; keep the best residual.
  double best = care_residual(A, G, Q, P);
  for (int step = 0; step < kNewtonSteps; ++step) {
    const MatrixXd K = r_llt.solve(B.transpose() * P);
    const MatrixXd next = solve_lyapunov(A - B * K, Q + K.transpose() * R * K);
    const double residual = care_residual(A, G, Q, next);
    if (!next.allFinite() || residual >= best) break;
    P = next;
    best = residual;
  }
  if (!P.allFinite() || (A - G * P).eigenvalues().real().maxCoeff() >= 0.0)
    throw std::invalid_argument("solve_care: no stabilising solution");
  return P;
}

Eigen::Vector3d torque_authority_Nm(const assembly::Effectiveness& b, double weight_N, std::span<const double> lower_F,
                                    std::span<const double> upper_F) {
  assembly::Allocator allocator(b);
  const std::size_t n = static_cast<std::size_t>(b.cols());
  std::vector<double> preferred(n, 0.0), f(n, 0.0);
  allocator.allocate(Eigen::Vector4d(weight_N, 0, 0, 0), lower_F, upper_F, preferred, f);
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t j = 0; j < n; ++j) {
    const double headroom = std::max(0.0, std::min({f[j] - lower_F[j], upper_F[j] - f[j], f[j]}));
    m += b.col(static_cast<Index>(j)).tail<3>().cwiseAbs() * headroom;
  }
  return m;
}

LqrDesign design_hover_lqr(const LqrWeights& w, double mass_kg, const Eigen::Matrix3d& inertia_B,
                           const Eigen::Vector3d& torque_authority) {
  LqrDesign d;
  d.A = assembly::rigid_hover_state_matrix();
  d.B = assembly::hover_wrench_input_matrix(mass_kg, inertia_B);
  assembly::StateVector x_max;
  const double tilt = w.tilt_deg * kDegToRad, yaw = w.yaw_deg * kDegToRad, rate = w.rate_deg_s * kDegToRad;
  x_max << w.position_m, w.position_m, w.position_m, tilt, tilt, yaw, w.velocity_m_s, w.velocity_m_s, w.velocity_m_s,
      rate, rate, rate;
  const Eigen::Vector4d u_max(w.thrust_fraction * mass_kg * kGravity_m_s2, w.torque_fraction * torque_authority.x(),
                              w.torque_fraction * torque_authority.y(), w.torque_fraction * torque_authority.z());
  if (!(x_max.array() > 0).all() || !(u_max.array() > 0).all() || !u_max.allFinite())
    throw std::invalid_argument("LQR weights: every acceptable error and input must be positive and finite");
  d.Q = x_max.array().square().inverse().matrix().asDiagonal();
  d.R = u_max.array().square().inverse().matrix().asDiagonal();
  // Scaled coordinates x = Sx xs, u = Su us: Q and R become identities.
  const MatrixXd As = x_max.cwiseInverse().asDiagonal() * d.A * x_max.asDiagonal();
  const MatrixXd Bs = x_max.cwiseInverse().asDiagonal() * d.B * u_max.asDiagonal();
  const MatrixXd Ps = solve_care(As, Bs, MatrixXd::Identity(assembly::kStates, assembly::kStates), MatrixXd::Identity(4, 4));
  d.P = x_max.cwiseInverse().asDiagonal() * Ps * x_max.cwiseInverse().asDiagonal();
  d.K = u_max.asDiagonal() * (Bs.transpose() * Ps) * x_max.cwiseInverse().asDiagonal();
  return d;
}

LqrController::LqrController(const LqrWeights& weights, double mass_kg, const Eigen::Matrix3d& inertia_B,
                             const Eigen::Vector3d& com_G, const Eigen::Vector3d& torque_authority)
    : design_(design_hover_lqr(weights, mass_kg, inertia_B, torque_authority)), mass_kg_(mass_kg), com_G_(com_G) {}

assembly::StateVector LqrController::error_state(const ControlState& s, const Setpoint& sp) const {
  const bool attitude = sp.guidance == scenario::Guidance::Attitude;
  const double yaw_sp = attitude ? std::atan2(sp.attitude_WB(1, 0), sp.attitude_WB(0, 0)) : sp.yaw_rad;
  const Eigen::Matrix3d R_h = yaw_rotation(yaw_sp);
  const Eigen::Matrix3d R_sp = attitude ? sp.attitude_WB : R_h;
  const Eigen::Vector3d com_W = s.position_W + s.R_WB * com_G_;
  const Eigen::Vector3d com_sp_W = sp.position_W + R_sp * com_G_;
  assembly::StateVector x;
  x.segment<3>(assembly::kPosX) = R_h.transpose() * (com_W - com_sp_W);
  x.segment<3>(assembly::kRoll) = euler_zyx(R_h.transpose() * s.R_WB);
  // The velocity error against the reference velocity, in body axes (the com's reference
  // velocity taken as the geometric centre's: a turning heading's R_sp com_G is left out).
  x.segment<3>(assembly::kVelU) = s.R_WB.transpose() * (s.velocity_W - sp.velocity_W);
  x.segment<3>(assembly::kRateP) = s.omega_B;
  if (attitude) {
    const Eigen::Vector3d ref = euler_zyx(R_h.transpose() * sp.attitude_WB);
    x(assembly::kRoll) -= ref.x();
    x(assembly::kPitch) -= ref.y();
    x(assembly::kPosX) = x(assembly::kPosY) = 0.0;
    x(assembly::kVelU) = x(assembly::kVelV) = 0.0;
  }
  return x;
}

Eigen::Vector4d LqrController::update(const ControlState& s, const Setpoint& sp) const {
  double hover_N = mass_kg_ * kGravity_m_s2;
  if (sp.guidance == scenario::Guidance::Attitude) hover_N /= std::max(sp.attitude_WB(2, 2), 0.2);
  Eigen::Vector4d u = Eigen::Vector4d(hover_N, 0, 0, 0) - design_.K * error_state(s, sp);
  u(0) = std::max(u(0), 0.0);
  return u;
}

}  // namespace ftasim::engine
