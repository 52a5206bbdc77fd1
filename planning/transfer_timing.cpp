// Transfer timing: knots along the polyline with its corners rounded, a speed profile's times, and the local stretching of knot intervals that break a limit.
#include "planning/transfer_timing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ftasim::planning {

namespace {

// The knots of the polyline with its corners rounded: each interior vertex is replaced by the
// circular arc tangent to both of its segments at `corner` (at most a third of either segment)
// from it, sampled every 15 degrees of turn at most; the segments between get knots no farther
// apart than `spacing`. For each knot its distance along the rounded path and the radius of the
// curve there (infinite on the straight parts). A turn sharper than 160 degrees keeps its vertex:
// the body stops there and turns back.
void place_knots(std::span<const Eigen::Vector3d> poly, double spacing, double corner, std::vector<Eigen::Vector3d>& pts,
                 std::vector<double>& dist, std::vector<double>& radius) {
  constexpr double kStraight = std::numeric_limits<double>::infinity();
  constexpr double kMaxTurn = 160.0 * std::numbers::pi / 180.0;
  // Drop repeated vertices.
  std::vector<Eigen::Vector3d> v;
  for (const Eigen::Vector3d& p : poly)
    if (v.empty() || (p - v.back()).norm() > 1e-9) v.push_back(p);
  const std::size_t m = v.size();
  pts.clear();
  dist.clear();
  radius.clear();
  const auto add = [&](const Eigen::Vector3d& p, double r) {
    dist.push_back(pts.empty() ? 0.0 : dist.back() + (p - pts.back()).norm());
    pts.push_back(p);
    radius.push_back(r);
  };
  // The arc at each interior vertex: its tangent length (0: no arc, the vertex kept).
  std::vector<double> arm(m, 0.0);
  for (std::size_t k = 1; k + 1 < m; ++k) {
    const Eigen::Vector3d in = v[k] - v[k - 1], out = v[k + 1] - v[k];
    const double turn = std::acos(std::clamp(in.dot(out) / (in.norm() * out.norm()), -1.0, 1.0));
    if (turn > 1e-6 && turn <= kMaxTurn) arm[k] = std::min({corner, in.norm() / 3.0, out.norm() / 3.0});
  }
  add(v[0], kStraight);
  for (std::size_t k = 0; k + 1 < m; ++k) {
    const Eigen::Vector3d dir = (v[k + 1] - v[k]).normalized();
    const Eigen::Vector3d a = v[k] + dir * arm[k], b = v[k + 1] - dir * arm[k + 1];
    // The straight part from a to b (a is already in when k > 0 and an arc ended there).
    const double len = (b - a).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    for (int i = 1; i <= pieces; ++i) add(i == pieces ? b : Eigen::Vector3d(a + (b - a) * (static_cast<double>(i) / pieces)), kStraight);
    if (k + 1 == m - 1) break;
    if (arm[k + 1] == 0.0) continue;  // the vertex itself is b
    // The arc round vertex k + 1, from b (tangent to dir) to the next segment's start.
    const Eigen::Vector3d out = (v[k + 2] - v[k + 1]).normalized();
    const double turn = std::acos(std::clamp(dir.dot(out), -1.0, 1.0));
    const double r = arm[k + 1] / std::tan(0.5 * turn);
    const Eigen::Vector3d n = (out - dir.dot(out) * dir).normalized();  // towards the inside of the turn
    const Eigen::Vector3d centre = b + r * n;
    const int steps = std::max(2, static_cast<int>(std::ceil(turn / (15.0 * std::numbers::pi / 180.0))));
    for (int i = 1; i <= steps; ++i) {
      const double alpha = turn * i / steps;
      add(centre + r * (-n * std::cos(alpha) + dir * std::sin(alpha)), r);
    }
  }
}

}  // namespace

CurvePeaks curve_peaks(const assembly::FlightSpline& spline, double begin_s, double end_s, double step_s) {
  CurvePeaks p;
  const int n = std::max(1, static_cast<int>(std::ceil((end_s - begin_s) / step_s)));
  for (int k = 0; k <= n; ++k) {
    const double t = k == n ? end_s - 1e-12 : begin_s + k * step_s;
    const auto x = spline.at(t);
    p.speed_m_s = std::max(p.speed_m_s, x.rate.head<3>().norm());
    p.acceleration_m_s2 = std::max(p.acceleration_m_s2, x.accel.head<3>().norm());
  }
  return p;
}

TimedCurve time_polyline(std::span<const Eigen::Vector3d> polyline, double yaw_start_deg, double yaw_end_deg,
                         double depart_s, const TimingLimits& limits, double knot_spacing_m, double corner_m) {
  if (polyline.size() < 2) throw std::invalid_argument("a transfer's polyline needs two points");
  const double v = limits.max_speed_m_s, a = limits.max_acceleration_m_s2;
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> dist, radius;
  place_knots(polyline, knot_spacing_m, corner_m, pts, dist, radius);
  const double L = dist.back();
  if (!(L > 0.0)) throw std::invalid_argument("a transfer's polyline has no length");
  const std::size_t n = pts.size();
  // The speed profile along the knots: at most v_max, on an arc at most the speed whose lateral
  // acceleration v^2 / r is 0.6 a_max, and a stop where a vertex is kept; then the forward and
  // backward passes of a tangential acceleration of 0.8 a_max from rest to rest (together
  // within a_max). Each interval at constant acceleration between its two speeds.
  std::vector<double> speed(n, v);
  speed.front() = speed.back() = 0.0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (std::isfinite(radius[k])) speed[k] = std::min(v, std::sqrt(0.6 * a * radius[k]));
    const Eigen::Vector3d in = pts[k] - pts[k - 1], out = pts[k + 1] - pts[k];
    if (!std::isfinite(radius[k]) && in.dot(out) < 0.0) speed[k] = 0.0;  // a turn back
  }
  const double a_t = 0.8 * a;
  for (std::size_t k = 1; k < n; ++k)
    speed[k] = std::min(speed[k], std::sqrt(speed[k - 1] * speed[k - 1] + 2.0 * a_t * (dist[k] - dist[k - 1])));
  for (std::size_t k = n - 1; k-- > 0;)
    speed[k] = std::min(speed[k], std::sqrt(speed[k + 1] * speed[k + 1] + 2.0 * a_t * (dist[k + 1] - dist[k])));
  std::vector<double> h(n - 1);  // knot intervals
  for (std::size_t i = 0; i + 1 < n; ++i) h[i] = 2.0 * (dist[i + 1] - dist[i]) / (speed[i] + speed[i + 1]);
  TimedCurve c;
  c.knots.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    c.knots[i] << pts[i], yaw_start_deg + (yaw_end_deg - yaw_start_deg) * (dist[i] / L);
  c.t_s.resize(n);
  const auto build = [&] {
    c.t_s[0] = depart_s;
    for (std::size_t i = 0; i + 1 < n; ++i) c.t_s[i + 1] = c.t_s[i] + h[i];
    c.spline = assembly::FlightSpline(c.t_s, c.knots);
  };
  // How far each interval's samples exceed the limits: max(|v| / v_max, sqrt(|a| / a_max)).
  constexpr int kSamples = 16;
  std::vector<double> excess(n - 1);
  const auto measure = [&] {
    double worst = 0.0;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      double e = 0.0;
      for (int k = 0; k <= kSamples; ++k) {
        const double t = k == kSamples ? c.t_s[i + 1] - 1e-12 : c.t_s[i] + h[i] * k / kSamples;
        const auto x = c.spline.at(t);
        e = std::max({e, x.rate.head<3>().norm() / v, std::sqrt(x.accel.head<3>().norm() / a)});
      }
      excess[i] = e;
      worst = std::max(worst, e);
    }
    return worst;
  };
  build();
  double worst = measure();
  for (int round = 0; round < 40 && worst > 1.0; ++round) {
    for (std::size_t i = 0; i + 1 < n; ++i)
      if (excess[i] > 1.0) h[i] *= std::min(excess[i], 2.0) * 1.02;
    build();
    worst = measure();
  }
  if (worst > 1.0) {  // the uniform stretch: the same curve, every rate over `worst`
    for (double& x : h) x *= worst * 1.001;
    build();
    worst = measure();
  }
  const CurvePeaks peaks = curve_peaks(c.spline, c.begin_s(), c.end_s(), 0.01);
  c.peak_speed_m_s = peaks.speed_m_s;
  c.peak_acceleration_m_s2 = peaks.acceleration_m_s2;
  return c;
}

}  // namespace ftasim::planning
