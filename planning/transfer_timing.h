// Transfer timing: a planned polyline flown as one spline path (assembly/flight_spline) from rest to rest within the speed and acceleration limits.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "assembly/flight_spline.h"

namespace ftasim::planning {

struct TimingLimits {
  double max_speed_m_s = 1.0;
  double max_acceleration_m_s2 = 1.0;
};

// The knots a spline path is written with (waypoints of `path: spline`: t_s, position_m,
// yaw_deg) and the curve the engine will fly through them.
struct TimedCurve {
  std::vector<double> t_s;
  std::vector<Eigen::Vector4d> knots;  // x, y, z (m), yaw (deg)
  assembly::FlightSpline spline;
  double peak_speed_m_s = 0.0;         // the largest sampled speed and acceleration
  double peak_acceleration_m_s2 = 0.0;
  double begin_s() const { return t_s.front(); }
  double end_s() const { return t_s.back(); }
};

// Times the polyline (at least two distinct points) as a spline path that departs from its
// first point at rest at depart_s and arrives at rest at its last one without stopping between.
// Knots: each corner rounded by the circular arc tangent to both of its segments corner_m (at
// most a third of either) from the vertex, sampled every 15 degrees, and points along the
// straight parts no farther apart than knot_spacing_m; a turn back sharper than 160 degrees
// keeps its vertex and stops there. So the curve cuts each corner by at most
// corner_m (1 / cos(turn / 2) - 1) / tan(turn / 2)... about 0.41 corner_m at a right angle, and the
// planner checks it. Times: a speed profile along the knots (on an arc as its lateral
// acceleration allows, forward and backward passes of the tangential acceleration from rest to
// rest), then each knot interval whose sampled speed or acceleration exceeds a limit is
// stretched and the curve built again, until none does (the last resort, a uniform stretch of
// the whole curve, scales speed by 1/s and acceleration by 1/s^2 and so always meets them). The
// yaw goes from yaw_start_deg to yaw_end_deg in proportion to the distance flown.
TimedCurve time_polyline(std::span<const Eigen::Vector3d> polyline, double yaw_start_deg, double yaw_end_deg,
                         double depart_s, const TimingLimits& limits, double knot_spacing_m = 0.5,
                         double corner_m = 0.2);

// The largest speed and acceleration of the curve's position over [begin, end], sampled every
// step_s (and at both ends).
struct CurvePeaks {
  double speed_m_s = 0.0, acceleration_m_s2 = 0.0;
};
CurvePeaks curve_peaks(const assembly::FlightSpline& spline, double begin_s, double end_s, double step_s);

}  // namespace ftasim::planning
