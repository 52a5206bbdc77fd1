// Assembly plan: the groups' forming places from the lattice, the assignment, then every flight in time order against the reservations of those planned before, and the scripts that fly them.
#include "planning/assembly_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"
#include "engine/random_stream.h"

namespace ftasim::planning {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHold_s = 0.2;      // every stop between two flights lasts at least this
constexpr double kSettle_s = 1.0;    // a body that just arrived or formed waits this long before it moves on
constexpr double kDockGap_s = 2.0;   // between the starts of two final approaches into one group
constexpr int kMaxApproachWaits = 16;  // a final approach waits for at most this many bodies passing
constexpr double kLiftMargin_m = 0.3;  // a take-off climbs to this much above the ground clearance

int modules_in(int level) { return 1 << (2 * level); }

// What the plan knows of the fractal's geometry at the goal.
struct Layout {
  int level = 0;
  double r_a = 0.0;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // the goal's yaw
  double yaw_deg = 0.0;
  // The centre of group (k, first) relative to the target's centre when assembled, world axes.
  Eigen::Vector3d relative(int k, int first) const {
    return R * assembly::group_centre_lattice(k, first, level).position(r_a);
  }
};

// A reservation until further notice: its index, to end it when its body's group leaves.
struct Provisional {
  std::size_t index = 0;
  int owner = 0;  // the module that names the body holding it
};

Eigen::Vector4d knot(const Eigen::Vector3d& p, double yaw_deg) { return Eigen::Vector4d(p.x(), p.y(), p.z(), yaw_deg); }

// A rest-to-rest flight along a straight line in `duration` (the two-knot spline: peak speed 1.5
// times the mean at mid-way, peak acceleration 6 L / T^2 at the ends).
double rest_to_rest_s(double length_m, double v_max, double a_max) {
  return std::max(1.5 * length_m / v_max, std::sqrt(6.0 * length_m / a_max));
}

Reservation capsule(int owner, double begin, double end, double radius, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Reservation r;
  r.owner = owner;
  r.begin_s = begin;
  r.end_s = end;
  r.radius_m = radius;
  r.centres = {a};
  if ((b - a).norm() > 0.0) r.centres.push_back(b);
  return r;
}

// A planned transfer of the level-`level` body named by module `body`, as the plan lists it.
PlannedFlight transfer_flight(const Transfer& tr, int body, int level) {
  PlannedFlight f;
  f.kind = FlightKind::Transfer;
  f.body = body;
  f.level = level;
  f.planner = tr.planner;
  f.iterations = tr.iterations;
  f.length_m = tr.length_m;
  f.depart_s = tr.depart_s;
  f.arrive_s = tr.arrive_s;
  f.t_s = tr.curve.t_s;
  f.knots = tr.curve.knots;
  return f;
}

// A body's script as knots of its receiving module's centre: pieces from rest to rest, joined by
// holds (a knot repeated later: the spline stops there, assembly/flight_spline.h).
struct Script {
  std::vector<double> t;
  std::vector<Eigen::Vector4d> p;
  void piece(const std::vector<double>& ts, const std::vector<Eigen::Vector4d>& ps) {
    std::size_t first = 0;
    if (!t.empty() && (ps.front() - p.back()).norm() < 1e-9) {
      if (ts.front() > t.back() + 1e-9) {  // hold where it is until the piece starts
        t.push_back(ts.front());
        p.push_back(p.back());
      }
      first = 1;
    }
    for (std::size_t i = first; i < ts.size(); ++i) {
      t.push_back(ts[i]);
      p.push_back(ps[i]);
    }
  }
};

}  // namespace

double body_radius_m(const assembly::ModuleSpec& spec, int level) {
  const double r_a = assembly::module_geometry(spec).submodule_circumradius_m;
  return std::ldexp(r_a, level + 1) + spec.rotor.radius_m;
}

AssemblyPlan plan_assembly(const AssemblyProblem& P) {
  AssemblyPlan plan;
  const int L = P.level;
  const int n = modules_in(L);
  const int candidates = static_cast<int>(P.candidates.size());
  if (L < 1) {
    plan.why = "a self-assembly needs a target of level 1 or more";
    return plan;
  }
  if (candidates < n) {
    plan.why = fmt::format("a level-{} target needs {} modules, {} given", L, n, candidates);
    return plan;
  }
  const scenario::PlanningSpec& S = P.planning;
  const double clearance = S.clearance_m;
  Layout lay;
  lay.level = L;
  lay.r_a = assembly::module_geometry(P.module).submodule_circumradius_m;
  lay.goal = P.goal_m;
  lay.yaw_deg = P.goal_yaw_deg;
  lay.R = Eigen::AngleAxisd(P.goal_yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<double> radius(static_cast<std::size_t>(L + 1));
  for (int k = 0; k <= L; ++k) radius[k] = body_radius_m(P.module, k);
  const auto& p = assembly::vertex_directions();

  // Staging gaps: a level-k body arriving into a level-(k+1) group waits on its slot axis this
  // far out from its slot, the larger of the stand-off and the gap at which its sphere keeps
  // the clearance from every other slot's (by the tetrahedron's symmetry the same for every sub).
  std::vector<double> gap(static_cast<std::size_t>(L));
  for (int k = 0; k < L; ++k) {
    const int sub = modules_in(k);
    const Eigen::Vector3d slot1 = lay.relative(k, sub) - lay.relative(k + 1, 0);
    const Eigen::Vector3d axis = lay.R * p[1];
    double g = P.standoff_m;
    for (;; g += 0.01) {
      bool apart = true;
      for (int t = 0; t < 4; ++t) {
        if (t == 1) continue;
        const Eigen::Vector3d other = lay.relative(k, t * sub) - lay.relative(k + 1, 0);
        if ((slot1 + axis * g - other).norm() < 2.0 * radius[k] + clearance) apart = false;
      }
      if (apart) break;
    }
    gap[k] = g;
  }
  // The footprint of a forming level-k group about its centre: its slots and its subs' staging
  // spheres; a group that docks on later forms out of its parent's way, beyond its own staging
  // point by its footprint, its staging sphere and the clearance.
  std::vector<double> footprint(static_cast<std::size_t>(L + 1));
  footprint[0] = radius[0];
  for (int k = 1; k <= L; ++k) {
    const int sub = modules_in(k - 1);
    const double out = (lay.relative(k - 1, sub) - lay.relative(k, 0)).norm() + gap[k - 1];
    footprint[k] = std::max(radius[k], out + footprint[k - 1]);
  }
  // Forming centres of every group, from the top: a sub-assembly 0 forms in its slot, the others
  // out from theirs (horizontally for p_1..p_3, so they do not sink towards the ground; up for p_4).
  std::vector<std::vector<Eigen::Vector3d>> forming(static_cast<std::size_t>(L + 1));
  std::vector<std::vector<Eigen::Vector3d>> slot(static_cast<std::size_t>(L + 1)), staging(static_cast<std::size_t>(L + 1));
  for (int k = 0; k <= L; ++k) {
    const std::size_t groups = static_cast<std::size_t>(modules_in(L - k));
    forming[k].resize(groups);
    slot[k].resize(groups);
    staging[k].resize(groups);
  }
  forming[L][0] = slot[L][0] = staging[L][0] = lay.goal;
  for (int k = L; k >= 1; --k) {
    const int size = modules_in(k), sub = modules_in(k - 1);
    for (int g = 0; g < modules_in(L - k); ++g) {
      const int first = g * size;
      for (int s = 0; s < 4; ++s) {
        const int child_first = first + s * sub;
        const std::size_t child = static_cast<std::size_t>(child_first / sub);
        const Eigen::Vector3d at = forming[k][g] + lay.relative(k - 1, child_first) - lay.relative(k, first);
        slot[k - 1][child] = at;
        if (s == 0) {
          forming[k - 1][child] = staging[k - 1][child] = at;
          continue;
        }
        const Eigen::Vector3d axis = lay.R * p[static_cast<std::size_t>(s)];
        staging[k - 1][child] = at + axis * gap[k - 1];
        Eigen::Vector3d out = axis;
        if (s != 3) out = Eigen::Vector3d(axis.x(), axis.y(), 0.0).normalized();
        forming[k - 1][child] = k - 1 == 0 ? staging[0][child]
                                            : staging[k - 1][child] + out * (footprint[k - 1] + radius[k - 1] + clearance);
      }
    }
  }
  // Where each module's first flight ends: its staging point if it arrives at level 1, else its
  // place in the largest group it receives (which forms there).
  const auto receiver_level = [&](int m) {
    int j = 0;
    while (j < L && m % modules_in(j + 1) == 0) ++j;
    return j;
  };
  std::vector<Eigen::Vector3d> destination(static_cast<std::size_t>(n));
  for (int m = 0; m < n; ++m) {
    const int j = receiver_level(m);
    const std::size_t g = static_cast<std::size_t>(m / modules_in(j));
    destination[m] = j == 0 ? staging[0][m] : forming[j][g] + lay.relative(0, m) - lay.relative(j, m);
  }
  // Take-off: straight up to a lift height above the ground's clearance.
  const double lift_z = radius[0] + clearance + kLiftMargin_m;
  const auto lift_point = [&](const CandidateStart& c) {
    return c.on_ground ? Eigen::Vector3d(c.position_m.x(), c.position_m.y(), std::max(c.position_m.z(), lift_z)) : c.position_m;
  };
  const auto takeoff_s = [&](const CandidateStart& c) {
    const double climb = (lift_point(c) - c.position_m).norm();
    return climb > 0.0 ? rest_to_rest_s(climb, S.max_speed_m_s, S.max_acceleration_m_s2) : 0.0;
  };

  // The assignment: cost = the straight-line flight time to the module's destination.
  plan.cost.resize(n, candidates);
  for (int m = 0; m < n; ++m)
    for (int c = 0; c < candidates; ++c) {
      const double d = (destination[m] - lift_point(P.candidates[c])).norm();
      const double v = S.max_speed_m_s, a = S.max_acceleration_m_s2;
      const double fly = d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
      const int fixed = P.candidates[c].fixed_slot;
      plan.cost(m, c) = fixed >= 0 && fixed != m ? kInf : takeoff_s(P.candidates[c]) + fly;
    }
  if (P.faulty.empty()) {
    plan.assignment.assignment = optimal_assignment(plan.cost);
  } else {
    plan.assignment = fault_aware_assignment(P.module, L, plan.cost, P.faulty, kMinMarginShare, P.check_point);
  }
  if (!plan.assignment.assignment.feasible) {
    plan.why = P.faulty.empty() ? "no assignment of the modules to the slots"
                                : "no placement of the faulty modules keeps every assembly on the way able to hover with margin";
    return plan;
  }
  const std::vector<int>& who = plan.assignment.assignment.candidate_of_slot;
  plan.slot_of_candidate.assign(static_cast<std::size_t>(candidates), -1);
  for (int m = 0; m < n; ++m) plan.slot_of_candidate[static_cast<std::size_t>(who[m])] = m;

  Airspace air(P.obstacles, P.field_min_m, P.field_max_m);
  std::vector<Provisional> open;  // reservations until further notice
  // Every module where it starts (owners: slot ids; a spare n + its candidate index), until it leaves.
  std::vector<std::size_t> at_start(static_cast<std::size_t>(candidates));
  for (int c = 0; c < candidates; ++c) {
    const int owner = plan.slot_of_candidate[c] >= 0 ? plan.slot_of_candidate[c] : n + c;
    at_start[c] = air.reservations().size();
    air.reserve(capsule(owner, 0.0, kInf, radius[0], P.candidates[c].position_m, lift_point(P.candidates[c])));
  }
  engine::RandomStream seeds(P.seed, engine::RandomPurpose::Planning);
  const auto next_seed = [&] { return static_cast<std::uint32_t>(seeds.next_u64()); };
  const auto fail = [&](std::string why) {
    plan.why = std::move(why);
    plan.flights.clear();
    return plan;
  };

  // The reservation each waiting body holds at its staging point with its approach corridor
  // (per level, per group), to end when it has docked.
  std::vector<std::vector<std::size_t>> corridor(static_cast<std::size_t>(L + 1));
  for (int k = 0; k <= L; ++k) corridor[k].assign(static_cast<std::size_t>(modules_in(L - k)), 0);
  // 1. Every module's first flight, in slot order: take-off, then the transfer to its destination.
  std::vector<double> ready(static_cast<std::size_t>(n));  // when each level-0 body is there
  for (int m = 0; m < n; ++m) {
    const CandidateStart& c = P.candidates[static_cast<std::size_t>(who[m])];
    const Eigen::Vector3d lift = lift_point(c);
    double t = 0.0;
    if (c.on_ground && (lift - c.position_m).norm() > 0.0) {
      PlannedFlight up;
      up.kind = FlightKind::TakeOff;
      up.body = m;
      up.planner = "vertical";
      up.depart_s = 0.0;
      up.arrive_s = takeoff_s(c);
      up.length_m = (lift - c.position_m).norm();
      up.t_s = {up.depart_s, up.arrive_s};
      up.knots = {knot(c.position_m, c.yaw_deg), knot(lift, c.yaw_deg)};
      plan.flights.push_back(up);
      t = up.arrive_s + kHold_s;
    }
    TransferRequest q;
    q.ignore_first = m;
    q.ignore_count = 1;
    q.start_m = lift;
    q.goal_m = destination[m];
    q.start_yaw_deg = c.yaw_deg;
    q.goal_yaw_deg = P.goal_yaw_deg;
    q.radius_m = radius[0];
    q.earliest_depart_s = t;
    q.seed = next_seed();
    if (P.check_point) P.check_point();
    const Transfer tr = plan_transfer(air, q, S);
    if (!tr.planned) return fail(fmt::format("module {} (slot {}): {}", who[m], m, tr.why));
    air.end_reservation(at_start[who[m]], tr.depart_s);
    air.reserve(transfer_reservation(tr, m, radius[0]));
    plan.flights.push_back(transfer_flight(tr, m, 0));
    ready[m] = tr.arrive_s;
    // It waits there: a receiver in its place, an arriving module on its slot axis (its approach
    // corridor to the slot held with it).
    const std::size_t g = static_cast<std::size_t>(m);
    corridor[0][g] = air.reservations().size();
    open.push_back({air.reservations().size(), m});
    air.reserve(capsule(m, tr.arrive_s, kInf, radius[0], destination[m], m % 4 == 0 ? destination[m] : slot[0][g]));
  }

  // 2. The groups, level by level: each group's arriving sub-assemblies (already at their
  // staging points at level 1; flown there from their forming places above) dock in the order
  // they are ready, one approach every kDockGap_s at most, the first once sub-assembly 0 has
  // settled.
  std::vector<std::vector<double>> formed(static_cast<std::size_t>(L + 1));
  formed[0] = ready;
  for (int k = 1; k <= L; ++k) {
    const int size = modules_in(k), sub = modules_in(k - 1);
    const int groups = modules_in(L - k);
    formed[k].assign(static_cast<std::size_t>(groups), 0.0);
    std::vector<double> staged(static_cast<std::size_t>(modules_in(L - k + 1)), 0.0);  // per level-(k-1) group
    if (k == 1) {
      for (int m = 0; m < n; ++m) staged[m] = ready[m];
    } else {
      // The level-(k-1) groups that dock on fly from their forming places to their staging
      // points, in the order they are formed.
      std::vector<int> movers;
      for (int c = 0; c < modules_in(L - k + 1); ++c)
        if (c % 4 != 0) movers.push_back(c);
      std::stable_sort(movers.begin(), movers.end(), [&](int a, int b) { return formed[k - 1][a] < formed[k - 1][b]; });
      for (const int c : movers) {
        const int first = c * sub;
        TransferRequest q;
        q.ignore_first = first;
        q.ignore_count = sub;
        q.start_m = forming[k - 1][c];
        q.goal_m = staging[k - 1][c];
        q.start_yaw_deg = q.goal_yaw_deg = P.goal_yaw_deg;
        q.radius_m = radius[k - 1];
        q.earliest_depart_s = formed[k - 1][c] + kSettle_s;
        q.seed = next_seed();
        if (P.check_point) P.check_point();
    const Transfer tr = plan_transfer(air, q, S);
        if (!tr.planned) return fail(fmt::format("the level-{} group of modules {} to {}: {}", k - 1, first, first + sub - 1, tr.why));
        // It leaves its forming place: what its modules held there ends.
        for (const Provisional& o : open)
          if (o.owner >= first && o.owner < first + sub) air.end_reservation(o.index, tr.depart_s);
        std::erase_if(open, [&](const Provisional& o) { return o.owner >= first && o.owner < first + sub; });
        air.reserve(transfer_reservation(tr, first, radius[k - 1]));
        corridor[k - 1][static_cast<std::size_t>(c)] = air.reservations().size();
        open.push_back({air.reservations().size(), first});
        air.reserve(capsule(first, tr.arrive_s, kInf, radius[k - 1], staging[k - 1][c], slot[k - 1][c]));
        plan.flights.push_back(transfer_flight(tr, first, k - 1));
        staged[c] = tr.arrive_s;
      }
      for (int c = 0; c < modules_in(L - k + 1); c += 4) staged[c] = formed[k - 1][c];
    }
    // The approaches.
    const double approach_s = gap[k - 1] / S.approach_speed_m_s;
    for (int g = 0; g < groups; ++g) {
      const int first = g * size;
      GroupSchedule gs;
      gs.level = k;
      gs.first_module = first;
      gs.forming_centre_m = forming[k][g];
      const std::size_t base = static_cast<std::size_t>(first / sub);
      std::vector<int> order = {1, 2, 3};
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return staged[base + a] < staged[base + b]; });
      double start = staged[base] + kSettle_s;
      for (std::size_t i = 0; i < order.size(); ++i) {
        const int s = order[i];
        const std::size_t c = base + static_cast<std::size_t>(s);
        start = std::max(i == 0 ? start : start + kDockGap_s, staged[c] + kHold_s);
        PlannedFlight f;
        f.kind = FlightKind::Approach;
        f.body = first + s * sub;
        f.level = k - 1;
        f.planner = "axial";
        f.depart_s = start;
        f.arrive_s = start + approach_s;
        f.length_m = gap[k - 1];
        f.t_s = {f.depart_s, f.arrive_s};
        f.knots = {knot(staging[k - 1][c], P.goal_yaw_deg), knot(slot[k - 1][c], P.goal_yaw_deg)};
        // Its corridor (reserved with its staging point) must be clear of everything but the group.
        TransferRequest q;
        q.ignore_first = first;
        q.ignore_count = size;
        q.radius_m = radius[k - 1];
        TimedCurve line;
        line.t_s = f.t_s;
        line.knots = f.knots;
        line.spline = assembly::FlightSpline(line.t_s, line.knots);
        double conflict = first_conflict_s(air, line, q, clearance, f.depart_s, f.arrive_s);
        // Blocked by a body passing (a reservation that ends): it waits at its staging point, as
        // reserved, until the last that blocks has gone, then flies in; a body parked for good
        // there (a reservation without end) leaves it no way in.
        for (int wait = 0; !std::isnan(conflict) && wait < kMaxApproachWaits; ++wait) {
          const Eigen::Vector3d at = line.spline.at(conflict).value.head<3>();
          double until = start;
          for (const int r : air.blocking(at, q.radius_m, clearance, Window{f.depart_s, f.arrive_s, first, size}))
            until = std::max(until, air.reservations()[static_cast<std::size_t>(r)].end_s);
          if (!(until < kInf) || !(until > start)) break;
          start = until + kHold_s;
          f.depart_s = start;
          f.arrive_s = start + approach_s;
          f.t_s = {f.depart_s, f.arrive_s};
          line.t_s = f.t_s;
          line.spline = assembly::FlightSpline(line.t_s, line.knots);
          conflict = first_conflict_s(air, line, q, clearance, f.depart_s, f.arrive_s);
        }
        if (!std::isnan(conflict))
          return fail(fmt::format("the final approach of modules {} to {} into their slot is blocked at {:.2f} s",
                                  f.body, f.body + sub - 1, conflict));
        plan.flights.push_back(f);
        gs.order.push_back(s);
        gs.approach_s.push_back(start);
        // Docked: its corridor ends, and it holds its slot (until the group leaves).
        air.end_reservation(corridor[k - 1][c], f.arrive_s);
        open.push_back({air.reservations().size(), f.body});
        air.reserve(capsule(f.body, f.arrive_s, kInf, radius[k - 1], slot[k - 1][c], slot[k - 1][c]));
      }
      gs.formed_s = start + approach_s;
      formed[k][g] = gs.formed_s;
      plan.groups.push_back(gs);
    }
  }
  plan.predicted_assembly_time_s = formed[L][0];

  // 3. The scripts: each slot's module flies its own flights and, as the receiving module of a
  // group, the group's (its centre's knots moved to the module's centre).
  plan.scripts.assign(static_cast<std::size_t>(candidates), {});
  for (int m = 0; m < n; ++m) {
    std::vector<const PlannedFlight*> mine;
    for (const PlannedFlight& f : plan.flights)
      if (f.body == m) mine.push_back(&f);
    std::stable_sort(mine.begin(), mine.end(), [](const PlannedFlight* a, const PlannedFlight* b) { return a->depart_s < b->depart_s; });
    const CandidateStart& c = P.candidates[static_cast<std::size_t>(who[m])];
    Script script;
    script.t = {0.0};
    script.p = {knot(c.position_m, c.yaw_deg)};
    for (const PlannedFlight* f : mine) {
      const Eigen::Vector3d shift = lay.relative(0, m) - lay.relative(f->level, m);
      std::vector<Eigen::Vector4d> ps = f->knots;
      for (Eigen::Vector4d& x : ps) x.head<3>() += shift;
      script.piece(f->t_s, ps);
    }
    std::vector<scenario::Waypoint>& out = plan.scripts[static_cast<std::size_t>(who[m])];
    for (std::size_t i = 1; i < script.t.size(); ++i) {  // the start pose at t = 0 is the body's own
      scenario::Waypoint w;
      w.t_s = script.t[i];
      w.position_m = {script.p[i].x(), script.p[i].y(), script.p[i].z()};
      w.yaw_deg = script.p[i][3];
      w.rpy_deg = {0.0, 0.0, w.yaw_deg};
      out.push_back(w);
    }
  }
  plan.planned = true;
  return plan;
}

}  // namespace ftasim::planning
