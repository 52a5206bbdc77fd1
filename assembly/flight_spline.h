// FlightSpline: the clamped C2 cubic spline through timed waypoints that a body's reference follows (`path: spline`), shared by the engine's guidance and the planner's timing.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

namespace ftasim::assembly {

// One curve in R^4 (x, y, z in metres and yaw in degrees, as the waypoints write them) through
// knots at strictly increasing times. Between knots it is the cubic Hermite segment of the knot
// values and rates; the rates make it twice continuously differentiable (the tridiagonal system
// of the C2 condition), with zero rate at the first and last knot, and at every knot equal to a
// neighbour: such a repeat is a stop, the body arrives at rest, holds the point until the
// repeat's time and starts again from rest. So a planned transfer flies through its waypoints
// without stopping, and a script says where it stops by writing the point twice.
//
// The planner times its paths on this curve and checks the samples of it that the engine's
// guidance will fly (planning/transfer_timing.h), so the validated and the flown path are one.
class FlightSpline {
 public:
  struct Sample {
    Eigen::Vector4d value = Eigen::Vector4d::Zero();  // position (m) and yaw (deg)
    Eigen::Vector4d rate = Eigen::Vector4d::Zero();   // per second
    Eigen::Vector4d accel = Eigen::Vector4d::Zero();  // per second squared
  };

  FlightSpline() = default;
  // times strictly increasing and finite, as many values (at least one). Throws
  // std::invalid_argument otherwise.
  FlightSpline(std::span<const double> times_s, std::span<const Eigen::Vector4d> values);

  // At t (right-continuous: at a knot, the segment that starts there): before the first knot its
  // value at rest, from the last on the last one's at rest.
  // Allocates nothing (a binary search for the segment).
  Sample at(double t_s) const;
  std::size_t knots() const { return t_.size(); }
  double begin_s() const { return t_.front(); }
  double end_s() const { return t_.back(); }
  const std::vector<double>& times_s() const { return t_; }
  const std::vector<Eigen::Vector4d>& values() const { return p_; }
  const std::vector<Eigen::Vector4d>& rates() const { return m_; }

 private:
  std::vector<double> t_;
  std::vector<Eigen::Vector4d> p_;  // knot values
  std::vector<Eigen::Vector4d> m_;  // knot rates
};

}  // namespace ftasim::assembly
