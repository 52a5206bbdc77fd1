// FlightSpline: the knot rates from the C2 condition (Thomas algorithm) and the Hermite evaluation.
#include "assembly/flight_spline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ftasim::assembly {

FlightSpline::FlightSpline(std::span<const double> times_s, std::span<const Eigen::Vector4d> values)
    : t_(times_s.begin(), times_s.end()), p_(values.begin(), values.end()), m_(values.size(), Eigen::Vector4d::Zero()) {
  if (t_.empty() || t_.size() != p_.size()) throw std::invalid_argument("a flight spline needs as many times as values, at least one");
  for (std::size_t i = 0; i < t_.size(); ++i) {
    if (!std::isfinite(t_[i]) || !p_[i].allFinite()) throw std::invalid_argument("a flight spline's knots must be finite");
    if (i > 0 && !(t_[i] > t_[i - 1])) throw std::invalid_argument("a flight spline's knot times must increase strictly");
  }
  const std::size_t n = t_.size();
  if (n < 3) return;  // one knot, or one segment at rest at both ends: every rate zero
  // Unknown rates m_1 .. m_{n-2}; m_0 = m_{n-1} = 0, and m_i = 0 where p_i repeats a neighbour.
  // Row i (C2 at knot i): h_i m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_{i-1} m_{i+1}
  //                       = 3 (h_i D_{i-1} + h_{i-1} D_i), D_j the slope of segment j.
  // A fixed rate's row is m_i = 0. Strictly diagonally dominant, so Thomas' elimination is stable.
  std::vector<double> sub(n, 0.0), diag(n, 1.0), sup(n, 0.0);
  std::vector<Eigen::Vector4d> rhs(n, Eigen::Vector4d::Zero());
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (p_[i] == p_[i - 1] || p_[i] == p_[i + 1]) continue;  // a stop: m_i = 0
    const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
    sub[i] = h1;
    diag[i] = 2.0 * (h0 + h1);
    sup[i] = h0;
    rhs[i] = 3.0 * (h1 * (p_[i] - p_[i - 1]) / h0 + h0 * (p_[i + 1] - p_[i]) / h1);
  }
  // Rows 0 and n-1 are m = 0 (sub, sup zero there).
  for (std::size_t i = 1; i < n; ++i) {
    const double w = sub[i] / diag[i - 1];
    diag[i] -= w * sup[i - 1];
    rhs[i] -= w * rhs[i - 1];
  }
  m_[n - 1] = rhs[n - 1] / diag[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) m_[i] = (rhs[i] - sup[i] * m_[i + 1]) / diag[i];
}

FlightSpline::Sample FlightSpline::at(double t_s) const {
  Sample s;
  if (t_.empty()) return s;
  if (t_s < t_.front() || t_.size() == 1) {
    s.value = p_.front();
    return s;
  }
  if (t_s >= t_.back()) {
    s.value = p_.back();
    return s;
  }
  // The segment [t_i, t_{i+1}) holding t.
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(t_.begin(), t_.end(), t_s) - t_.begin()) - 1;
  const double h = t_[i + 1] - t_[i];
  const double u = (t_s - t_[i]) / h;
  const double u2 = u * u, u3 = u2 * u;
  const Eigen::Vector4d& p0 = p_[i];
  const Eigen::Vector4d& p1 = p_[i + 1];
  const Eigen::Vector4d m0 = m_[i] * h, m1 = m_[i + 1] * h;  // rates per unit of u
  // Hermite basis and its derivatives in u.
  s.value = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1;
  s.rate = ((6 * u2 - 6 * u) * p0 + (3 * u2 - 4 * u + 1) * m0 + (-6 * u2 + 6 * u) * p1 + (3 * u2 - 2 * u) * m1) / h;
  s.accel = ((12 * u - 6) * p0 + (6 * u - 4) * m0 + (-12 * u + 6) * p1 + (6 * u - 2) * m1) / (h * h);
  return s;
}

}  // namespace ftasim::assembly
