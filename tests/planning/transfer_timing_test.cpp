// Tests of planning/transfer_timing: limits kept on the flown curve, rest at both ends, every vertex passed without a stop, close to the polyline.
#include "planning/transfer_timing.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

namespace ftasim::planning {
namespace {

// Distance from p to the polyline.
double polyline_distance(const std::vector<Eigen::Vector3d>& poly, const Eigen::Vector3d& p) {
  double d = 1e300;
  for (std::size_t i = 0; i + 1 < poly.size(); ++i) {
    const Eigen::Vector3d ab = poly[i + 1] - poly[i];
    const double u = std::clamp((p - poly[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    d = std::min(d, (p - poly[i] - u * ab).norm());
  }
  return d;
}

void expect_within_limits(const TimedCurve& c, const TimingLimits& lim) {
  const CurvePeaks fine = curve_peaks(c.spline, c.begin_s(), c.end_s(), 0.001);
  EXPECT_LE(fine.speed_m_s, lim.max_speed_m_s * 1.005);
  EXPECT_LE(fine.acceleration_m_s2, lim.max_acceleration_m_s2 * 1.005);
}

TEST(TransferTiming, AStraightFlightKeepsItsLimitsAndTakesLittleLongerThanTheTrapezoid) {
  const std::vector<Eigen::Vector3d> line = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(6, 2, 3)};
  const TimingLimits lim{1.0, 1.0};
  const TimedCurve c = time_polyline(line, 0.0, 90.0, 4.0, lim);
  expect_within_limits(c, lim);
  EXPECT_EQ(c.begin_s(), 4.0);
  const double L = (line[1] - line[0]).norm();
  const double trapezoid = L / lim.max_speed_m_s + lim.max_speed_m_s / lim.max_acceleration_m_s2;  // the fastest rest-to-rest
  EXPECT_GE(c.end_s() - c.begin_s(), trapezoid - 1e-9);
  EXPECT_LE(c.end_s() - c.begin_s(), 1.25 * trapezoid);
  // At rest at both ends, on the line throughout, the yaw in proportion to the distance.
  EXPECT_EQ(c.spline.at(c.begin_s()).rate.head<3>().norm(), 0.0);
  EXPECT_LT(c.spline.at(c.end_s() - 1e-9).rate.head<3>().norm(), 1e-6);
  EXPECT_LT((c.spline.at(c.end_s()).value.head<3>() - line[1]).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(c.spline.at(c.end_s()).value[3], 90.0);
  for (double t = c.begin_s(); t < c.end_s(); t += 0.05) {
    const Eigen::Vector3d p = c.spline.at(t).value.head<3>();
    EXPECT_LT(polyline_distance(line, p), 1e-9) << t;
    const double along = (p - line[0]).norm() / L;
    EXPECT_NEAR(c.spline.at(t).value[3], 90.0 * along, 1e-6) << t;
  }
}

TEST(TransferTiming, ATourTurnsItsCornersWithoutStoppingAndStaysCloseToThePolyline) {
  const std::vector<Eigen::Vector3d> tour = {Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(4, 0, 2), Eigen::Vector3d(4, 3, 2.5),
                                             Eigen::Vector3d(1, 5, 2.5), Eigen::Vector3d(1, 8, 2)};
  for (const TimingLimits lim : {TimingLimits{1.0, 1.0}, TimingLimits{2.0, 0.5}, TimingLimits{0.5, 2.0}}) {
    const TimedCurve c = time_polyline(tour, 0.0, 0.0, 0.0, lim);
    expect_within_limits(c, lim);
    double worst = 0.0;
    for (double t = c.begin_s(); t <= c.end_s(); t += 0.01) worst = std::max(worst, polyline_distance(tour, c.spline.at(t).value.head<3>()));
    EXPECT_LT(worst, 0.1) << lim.max_speed_m_s << " " << lim.max_acceleration_m_s2;
    // Not much slower than a rest-to-rest flight of the same length along a straight line.
    double L = 0.0;
    for (std::size_t v = 0; v + 1 < tour.size(); ++v) L += (tour[v + 1] - tour[v]).norm();
    const double straight = L / lim.max_speed_m_s + lim.max_speed_m_s / lim.max_acceleration_m_s2;
    std::printf("limits %.1f m/s %.1f m/s2: %.2f s against %.2f s straight, %.3f m off the polyline at most\n",
                lim.max_speed_m_s, lim.max_acceleration_m_s2, c.end_s() - c.begin_s(), straight, worst);
    EXPECT_GT(c.end_s() - c.begin_s(), straight);
    // Each corner is cut by little (a right angle by 0.41 of the corner's 0.2 m arm) and
    // passed at speed.
    for (std::size_t v = 1; v + 1 < tour.size(); ++v) {
      double nearest = 1e300, t_nearest = 0.0;
      for (double t = c.begin_s(); t <= c.end_s(); t += 0.001) {
        const double d = (c.spline.at(t).value.head<3>() - tour[v]).norm();
        if (d < nearest) nearest = d, t_nearest = t;
      }
      EXPECT_LT(nearest, 0.41 * 0.2 + 0.01) << v;
      // On the arc of radius 0.2 m / tan(turn / 2) the profile allows a lateral 0.6 a_max.
      const Eigen::Vector3d in = (tour[v] - tour[v - 1]).normalized(), out = (tour[v + 1] - tour[v]).normalized();
      const double arc_radius = 0.2 / std::tan(0.5 * std::acos(in.dot(out)));
      const double arc_speed = std::min(lim.max_speed_m_s, std::sqrt(0.6 * lim.max_acceleration_m_s2 * arc_radius));
      EXPECT_GT(c.spline.at(t_nearest).rate.head<3>().norm(), 0.5 * arc_speed) << "no stop at vertex " << v;
    }
    // Within 5 % of stopping at every vertex with the profile's tangential acceleration of
    // 0.8 a_max (faster where the corners allow speed).
    double stopping = 0.0;
    for (std::size_t v = 0; v + 1 < tour.size(); ++v) {
      const double len = (tour[v + 1] - tour[v]).norm(), vm = lim.max_speed_m_s, am = 0.8 * lim.max_acceleration_m_s2;
      stopping += len >= vm * vm / am ? len / vm + vm / am : 2.0 * std::sqrt(len / am);
    }
    EXPECT_LT(c.end_s() - c.begin_s(), 1.05 * stopping);
  }
}

TEST(TransferTiming, RefusesAPolylineWithoutLength) {
  const std::vector<Eigen::Vector3d> one = {Eigen::Vector3d(0, 0, 1)};
  const std::vector<Eigen::Vector3d> same = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 1)};
  EXPECT_THROW(time_polyline(one, 0, 0, 0, {}), std::invalid_argument);
  EXPECT_THROW(time_polyline(same, 0, 0, 0, {}), std::invalid_argument);
}

}  // namespace
}  // namespace ftasim::planning
