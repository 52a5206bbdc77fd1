// Transfer planner: the straight flight when it is free, else OMPL (RRT-Connect or RRT*) with every generator seeded per query, simplified, timed and checked on the flown curve; waiting when reservations block.
#include "planning/transfer_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

namespace ftasim::planning {

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// OMPL seeds each generator from one process-wide sequence in creation order (PITFALLS.md), so
// plans made in another order or on other threads would differ. Every generator a query uses
// gets the query's seed instead: the state sampler, the planner's own and the simplifier's.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) { rng_.setLocalSeed(seed); }
};
class SeededRrtConnect : public og::RRTConnect {
 public:
  SeededRrtConnect(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTConnect(si) { rng_.setLocalSeed(seed); }
};
class SeededRrtStar : public og::RRTstar {
 public:
  SeededRrtStar(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTstar(si) { rng_.setLocalSeed(seed); }
};
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) { rng_.setLocalSeed(seed); }
};

// OMPL's log is process-wide and would print to stderr from inside a run.
void quiet_ompl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });
}

// The planner keeps this much more clearance than the check of the flown curve asks for (the
// timed curve cuts each corner by up to about 8 cm, planning/transfer_timing.h), tapered to
// none at the transfer's ends (planning_clearance).
constexpr double kPlanInflation_m = 0.1;
// Spacing of the checks along a straight segment and OMPL's motion checks.
constexpr double kMotionCheck_m = 0.02;
// How many departures a transfer tries before it gives up (each after a blocking reservation ends).
constexpr int kMaxDepartures = 16;
// A waiting body leaves this long after the reservation that blocked it ends.
constexpr double kWaitMargin_s = 0.05;
// OMPL's extension step.
constexpr double kRange_m = 1.5;

// The clearance the planner keeps at p: the full inflation away from the transfer's ends,
// tapering to none at them (a staging point may lie just at the clearance from its group).
constexpr double kTaper_m = 0.5;
double planning_clearance(const TransferRequest& req, double clearance, const Eigen::Vector3d& p) {
  const double near = std::min((p - req.start_m).norm(), (p - req.goal_m).norm());
  return clearance + kPlanInflation_m * std::min(1.0, near / kTaper_m);
}

bool segment_free(const Airspace& air, const TransferRequest& req, double clearance, const Window& w) {
  const Eigen::Vector3d a = req.start_m, b = req.goal_m;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kMotionCheck_m)));
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / n);
    if (!air.free(p, req.radius_m, planning_clearance(req, clearance, p), w)) return false;
  }
  return true;
}

// OMPL's path in R^3 within the airspace's bounds, or none within the iteration budget.
std::optional<std::vector<Eigen::Vector3d>> ompl_path(const Airspace& air, const TransferRequest& req,
                                                      const scenario::PlanningSpec& settings, const Window& w,
                                                      double clearance, std::int64_t& iterations) {
  quiet_ompl();
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int k = 0; k < 3; ++k) {
    bounds.setLow(k, air.bounds_min_m()[k]);
    bounds.setHigh(k, air.bounds_max_m()[k]);
  }
  space->setBounds(bounds);
  const std::uint32_t seed = req.seed;
  space->setStateSamplerAllocator(
      [seed](const ob::StateSpace* s) -> ob::StateSamplerPtr { return std::make_shared<SeededSampler>(s, seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&air, &w, &req, clearance](const ob::State* s) {
    const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    const Eigen::Vector3d p(v[0], v[1], v[2]);
    return air.free(p, req.radius_m, planning_clearance(req, clearance, p), w);
  });
  si->setStateValidityCheckingResolution(std::min(1.0, kMotionCheck_m / space->getMaximumExtent()));
  si->setup();
  ob::ScopedState<ob::RealVectorStateSpace> start(space), goal(space);
  for (int k = 0; k < 3; ++k) start[k] = req.start_m[k], goal[k] = req.goal_m[k];
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal);
  std::shared_ptr<ob::Planner> planner;
  if (settings.planner == scenario::Planner::RrtStar) {
    auto p = std::make_shared<SeededRrtStar>(si, seed ^ 0x5bd1e995u);
    p->setRange(kRange_m);
    planner = p;
  } else {
    auto p = std::make_shared<SeededRrtConnect>(si, seed ^ 0x5bd1e995u);
    p->setRange(kRange_m);
    planner = p;
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  ob::IterationTerminationCondition budget(static_cast<unsigned>(settings.iterations));
  const ob::PlannerStatus status = planner->solve(budget);
  iterations += budget.getTimesCalled();
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return std::nullopt;
  og::PathGeometric path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  // Simplify without OMPL's B-spline smoothing (the timing smooths) nor checkAndRepair (it
  // samples with a generator of its own): shortcuts, fewer vertices, close ones merged.
  SeededSimplifier simplifier(si, seed ^ 0x27d4eb2fu);
  for (int round = 0; round < 3; ++round) {
    simplifier.shortcutPath(path);
    simplifier.reduceVertices(path);
    simplifier.collapseCloseVertices(path);
  }
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const double* v = path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
    out.emplace_back(v[0], v[1], v[2]);
  }
  // The path starts and ends exactly at the request's points.
  out.front() = req.start_m;
  out.back() = req.goal_m;
  return out;
}

// The earliest end of a reservation that overlaps the window and is not ignored, after `after`.
std::optional<double> next_release_s(const Airspace& air, const Window& w, double after) {
  std::optional<double> best;
  for (const Reservation& r : air.reservations()) {
    if (w.ignores(r.owner)) continue;
    if (r.begin_s > w.end_s || r.end_s < w.begin_s || r.end_s <= after) continue;
    if (!best || r.end_s < *best) best = r.end_s;
  }
  return best;
}

double polyline_length(const std::vector<Eigen::Vector3d>& p) {
  double L = 0.0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) L += (p[i + 1] - p[i]).norm();
  return L;
}

}  // namespace

double first_conflict_s(const Airspace& airspace, const TimedCurve& curve, const TransferRequest& request,
                        double clearance_m, double window_begin_s, double window_end_s) {
  const Window w{window_begin_s, window_end_s, request.ignore_first, request.ignore_count};
  const double t0 = curve.begin_s(), t1 = curve.end_s();
  const int n = static_cast<int>(std::ceil((t1 - t0) / kCurveCheckStep_s));
  for (int k = 0; k <= n; ++k) {
    const double t = std::min(t0 + k * kCurveCheckStep_s, t1);
    if (!airspace.free(curve.spline.at(t).value.head<3>(), request.radius_m, clearance_m, w)) return t;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

Reservation transfer_reservation(const Transfer& transfer, int owner, double radius_m) {
  Reservation r;
  r.owner = owner;
  r.begin_s = transfer.depart_s;
  r.end_s = transfer.arrive_s;
  r.radius_m = radius_m;
  const int n = static_cast<int>(std::ceil((transfer.arrive_s - transfer.depart_s) / kCurveCheckStep_s));
  for (int k = 0; k <= n; ++k)
    r.centres.push_back(
        transfer.curve.spline.at(std::min(transfer.depart_s + k * kCurveCheckStep_s, transfer.arrive_s)).value.head<3>());
  return r;
}

Transfer plan_transfer(const Airspace& airspace, const TransferRequest& req, const scenario::PlanningSpec& settings) {
  Transfer out;
  const double clearance = settings.clearance_m;
  const TimingLimits limits{settings.max_speed_m_s, settings.max_acceleration_m_s2};
  const double direct_m = (req.goal_m - req.start_m).norm();
  if (!(direct_m > 1e-9)) {
    out.why = "start and goal are the same point";
    return out;
  }
  if (airspace.static_distance_m(req.start_m) < req.radius_m + clearance) {
    out.why = "the start is within the clearance of the ground or an obstacle";
    return out;
  }
  if (airspace.static_distance_m(req.goal_m) < req.radius_m + clearance) {
    out.why = "the goal is within the clearance of the ground or an obstacle";
    return out;
  }
  // The direct flight's duration: the first guess at the window a departure needs.
  const std::vector<Eigen::Vector3d> direct = {req.start_m, req.goal_m};
  const double direct_s = time_polyline(direct, req.start_yaw_deg, req.goal_yaw_deg, 0.0, limits).end_s();
  double depart = req.earliest_depart_s;
  for (int attempt = 0; attempt < kMaxDepartures; ++attempt) {
    ++out.departures_tried;
    double horizon = depart + 1.5 * direct_s + 2.0;
    bool wait = false;
    for (int widen = 0; widen < 4 && !wait; ++widen) {
      const Window w{depart, horizon, req.ignore_first, req.ignore_count};
      std::vector<Eigen::Vector3d> poly;
      std::string planner = "straight";
      if (!airspace.free(req.start_m, req.radius_m, clearance, w) || !airspace.free(req.goal_m, req.radius_m, clearance, w)) {
        wait = true;  // someone holds the start or the goal in this window
        break;
      }
      if (segment_free(airspace, req, clearance, w)) {
        poly = direct;
      } else {
        auto found = ompl_path(airspace, req, settings, w, clearance, out.iterations);
        if (!found) {
          wait = true;
          break;
        }
        poly = std::move(*found);
        planner = settings.planner == scenario::Planner::RrtStar ? "rrtstar" : "rrtconnect";
      }
      // Time it; where the flown curve breaks the clearance, knots closer together keep it
      // nearer the polyline.
      std::optional<TimedCurve> valid;
      double widest_end = horizon;
      for (const double spacing : {0.5, 0.25, 0.125}) {
        TimedCurve curve = time_polyline(poly, req.start_yaw_deg, req.goal_yaw_deg, depart, limits, spacing, 0.4 * spacing);
        widest_end = std::max(widest_end, curve.end_s());
        if (std::isnan(first_conflict_s(airspace, curve, req, clearance, depart, curve.end_s()))) {
          valid = std::move(curve);
          break;
        }
      }
      if (valid) {
        out.planned = true;
        out.planner = planner;
        out.polyline = std::move(poly);
        out.length_m = polyline_length(out.polyline);
        out.curve = std::move(*valid);
        out.depart_s = out.curve.begin_s();
        out.arrive_s = out.curve.end_s();
        return out;
      }
      if (widest_end > horizon + 1e-9) {
        horizon = widest_end + 1.0;  // the flight outlasts the window planned in: plan in the longer one
        continue;
      }
      wait = true;
    }
    // Wait for the next reservation in the way to end, and try again.
    const std::optional<double> release = next_release_s(airspace, Window{depart, horizon, req.ignore_first, req.ignore_count}, depart);
    if (!release) {
      out.why = "no free path within " + std::to_string(settings.iterations) + " iterations, and nothing in the way to wait for";
      return out;
    }
    depart = *release + kWaitMargin_s;
  }
  out.why = "still blocked after " + std::to_string(kMaxDepartures) + " departures";
  return out;
}

}  // namespace ftasim::planning
