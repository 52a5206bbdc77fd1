// Transfer planner: one body's collision-free flight from a point to a point, planned with OMPL in R^3 and timed as a spline path, avoiding what the airspace holds over its time window.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "engine/scenario.h"
#include "planning/airspace.h"
#include "planning/transfer_timing.h"

namespace ftasim::planning {

struct TransferRequest {
  // Whose reservations do not block it: owners ignore_first .. + ignore_count - 1 (the body's
  // own; a group's: its modules' ids).
  int ignore_first = 0;
  int ignore_count = 1;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero(), goal_m = Eigen::Vector3d::Zero();
  double start_yaw_deg = 0.0, goal_yaw_deg = 0.0;
  double radius_m = 0.5;          // the body's bounding sphere
  double earliest_depart_s = 0.0;  // it may leave then or later
  std::uint32_t seed = 1;         // every OMPL generator of this query (RNG::setLocalSeed)
};

// What a query found. Planned: the polyline (straight when the direct flight is free, else
// OMPL's, simplified) and its timed curve, which departs at depart_s (the earliest departure
// for which a valid curve was found: a later one after waiting for a blocking reservation to end)
// and arrives at arrive_s; every 0.05 s sample of the curve is free in the airspace over
// [depart_s, arrive_s] with the full clearance.
struct Transfer {
  bool planned = false;
  std::string why;  // when not planned
  std::string planner;  // "straight", "rrtconnect" or "rrtstar"
  std::vector<Eigen::Vector3d> polyline;
  TimedCurve curve;
  double depart_s = 0.0, arrive_s = 0.0;
  double length_m = 0.0;        // of the polyline
  std::int64_t iterations = 0;  // OMPL's, over every departure tried
  int departures_tried = 0;
};

// The sampling interval of every validity check of a flown curve.
inline constexpr double kCurveCheckStep_s = 0.05;

// Plans the request's transfer in the airspace with the planning settings (planner, iteration
// budget per OMPL query, clearance, speed and acceleration limits). Deterministic: the result
// is a function of its arguments alone (seeded generators, iteration counts, no clocks), so
// plans made in any order or on any thread agree. Thread-safe for distinct calls on one
// airspace (it is only read).
Transfer plan_transfer(const Airspace& airspace, const TransferRequest& request, const scenario::PlanningSpec& settings);

// The volume the transfer holds for `owner`: its body's sphere along the curve's 0.05 s samples
// over [depart_s, arrive_s].
Reservation transfer_reservation(const Transfer& transfer, int owner, double radius_m);

// Whether every 0.05 s sample of the curve over [begin, end] is free for the request's body in
// the window [window_begin, window_end] with `clearance_m`; the first time that is not (NaN if none).
double first_conflict_s(const Airspace& airspace, const TimedCurve& curve, const TransferRequest& request,
                        double clearance_m, double window_begin_s, double window_end_s);

}  // namespace ftasim::planning
