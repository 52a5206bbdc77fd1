// A self-assembly scenario planned: candidates from `initial`, the scripted scenario and plan.json from the plan.
#include "tools/plan/scenario_plan.h"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "engine/initial_contacts.h"
#include "engine/random_stream.h"
#include "planning/airspace.h"

namespace ftasim::plan {

namespace {
const char* kind_word(planning::FlightKind k) {
  return k == planning::FlightKind::TakeOff ? "take_off" : k == planning::FlightKind::Approach ? "approach" : "transfer";
}
}  // namespace

std::vector<scenario::InitialBody> scatter_modules(const scenario::Scenario& s) {
  const scenario::ScatterSpec& sc = *s.scatter;
  engine::RandomStream draw(s.sim.seed, engine::RandomPurpose::Scatter);
  std::vector<scenario::InitialBody> out;
  // Random sequential placement: each draw kept if it keeps the separation from those before
  // and its module's bounding sphere (with the planner's clearance) from every obstacle; the
  // loader refused boxes too small for the separation, so this many tries run out only where
  // obstacles fill the box.
  const double keep_out_m = planning::body_radius_m(s.module, 0) + s.planning.clearance_m;
  const int tries = 1000 * sc.count;
  for (int t = 0; t < tries && static_cast<int>(out.size()) < sc.count; ++t) {
    scenario::InitialBody b;
    b.free_slot = true;
    b.first_module = -1;
    b.on_ground = sc.on_ground;
    const double x = draw.uniform(sc.min_m[0], sc.max_m[0]), y = draw.uniform(sc.min_m[1], sc.max_m[1]);
    const double z = sc.on_ground ? 0.0 : draw.uniform(sc.min_m[2], sc.max_m[2]);
    b.rpy_deg = {0.0, 0.0, draw.uniform(-180.0, 180.0)};
    bool apart = true;
    for (const scenario::InitialBody& o : out)
      apart = apart && std::hypot(o.position_m[0] - x, o.position_m[1] - y) >= sc.min_separation_m;
    if (!apart) continue;
    b.position_m = {x, y, sc.on_ground ? engine::resting_centre_height_m(s.module, 0, b.rpy_deg) : z};
    const Eigen::Vector3d centre(b.position_m[0], b.position_m[1], b.position_m[2]);
    bool clear = true;
    for (const scenario::Obstacle& o : s.obstacles) clear = clear && planning::obstacle_distance_m(o, centre) >= keep_out_m;
    if (!clear) continue;
    out.push_back(b);
  }
  if (static_cast<int>(out.size()) < sc.count)
    throw std::runtime_error(fmt::format("scatter: only {} of {} modules fit in the box {} m apart{} (seed {})", out.size(),
                                         sc.count, sc.min_separation_m,
                                         s.obstacles.empty() ? "" : " and clear of the obstacles", s.sim.seed));
  // The faulty groups take the modules in draw order (the draws are the randomness).
  std::size_t next = 0;
  for (const scenario::ScatterSpec::Faulty& g : sc.faulty)
    for (int i = 0; i < g.count; ++i) out[next++].faults = g.faults;
  return out;
}

planning::AssemblyProblem assembly_problem(const scenario::Scenario& s) {
  planning::AssemblyProblem p;
  p.module = s.module;
  p.level = s.assembly.level;
  const scenario::GoalSpec goal = s.assembly.goal.value_or(scenario::GoalSpec{});
  p.goal_m = Eigen::Vector3d(goal.position_m[0], goal.position_m[1], goal.position_m[2]);
  p.goal_yaw_deg = goal.yaw_deg;
  for (const scenario::InitialBody& b : s.initial) {
    if (!b.faults.empty()) {
      planning::FaultyModule f;
      f.module = static_cast<int>(p.candidates.size());
      for (const scenario::KnownFault& k : b.faults)
        f.thrust_factor[static_cast<std::size_t>(k.k)] = k.mode == scenario::FaultMode::Off ? 0.0 : k.factor;
      p.faulty.push_back(f);
    }
    planning::CandidateStart c;
    c.position_m = Eigen::Vector3d(b.position_m[0], b.position_m[1], b.position_m[2]);
    c.yaw_deg = b.rpy_deg[2];
    c.on_ground = b.on_ground;
    c.fixed_slot = b.free_slot ? -1 : b.first_module;
    p.candidates.push_back(c);
  }
  p.obstacles = s.obstacles;
  p.planning = s.planning;
  p.standoff_m = s.planning.standoff_m.value_or(s.docking.standoff_m);
  p.seed = s.sim.seed;
  // The field: everything the modules and the goal span, with room round it.
  Eigen::Vector3d lo = p.goal_m, hi = p.goal_m;
  for (const auto& c : p.candidates) lo = lo.cwiseMin(c.position_m), hi = hi.cwiseMax(c.position_m);
  const double room = 10.0 + std::ldexp(1.0, s.assembly.level + 1);
  p.field_min_m = Eigen::Vector3d(lo.x() - room, lo.y() - room, 0.0);
  p.field_max_m = Eigen::Vector3d(hi.x() + room, hi.y() + room, hi.z() + room);
  return p;
}

PlannedScenario plan_scenario(const scenario::Scenario& given, const std::function<void()>& check_point) {
  PlannedScenario out;
  scenario::Scenario s = given;
  if (s.scatter) {
    try {
      s.initial = scatter_modules(s);
    } catch (const std::runtime_error& e) {
      out.plan.why = e.what();
      return out;
    }
    s.scatter.reset();
  }
  planning::AssemblyProblem problem = assembly_problem(s);
  problem.check_point = check_point;
  out.plan = planning::plan_assembly(problem);
  if (!out.plan.planned) return out;
  for (std::size_t c = 0; c < s.initial.size(); ++c)
    if (!s.initial[c].faults.empty() && out.plan.slot_of_candidate[c] < 0) ++out.spares_used;
  // The modules the plan leaves out are spares: ids after the target's, in the order listed; each
  // stays where it is (resting, or holding its place in the air), its place reserved by the plan.
  std::vector<int> module_of(s.initial.size());
  int next_spare = 1 << (2 * s.assembly.level);
  for (std::size_t c = 0; c < s.initial.size(); ++c)
    module_of[c] = out.plan.slot_of_candidate[c] >= 0 ? out.plan.slot_of_candidate[c] : next_spare++;
  scenario::Scenario f = s;
  f.assembly.goal.reset();
  f.planning = scenario::PlanningSpec{};
  f.faults.clear();
  for (std::size_t c = 0; c < f.initial.size(); ++c) {
    scenario::InitialBody& b = f.initial[c];
    // Its known faults, on its slot's rotors from the start, known at once.
    for (const scenario::KnownFault& k : b.faults) {
      scenario::FaultSpec fs;
      fs.t_s = 0.0;
      fs.pick = scenario::FaultPick::ModuleRotor;
      fs.module = module_of[c];
      fs.k = k.k;
      fs.mode = k.mode;
      fs.factor = k.factor;
      fs.detection = scenario::FaultDetection::Immediate;
      f.faults.push_back(fs);
    }
    b.faults.clear();
    b.free_slot = false;
    b.first_module = module_of[c];
    b.guidance = scenario::Guidance::Position;
    b.waypoints = out.plan.scripts[c];
    b.path = b.waypoints.empty() ? scenario::Path::Steps : scenario::Path::Spline;  // a spare holds its start
  }
  out.scripted = std::move(f);
  return out;
}

nlohmann::json plan_json(const scenario::Scenario& s, const PlannedScenario& p) {
  const planning::AssemblyPlan& plan = p.plan;
  nlohmann::json j;
  j["scenario"] = s.name;
  j["level"] = s.assembly.level;
  j["planned"] = plan.planned;
  if (!plan.planned) j["why"] = plan.why;
  nlohmann::json assignment = nlohmann::json::array();
  const auto& who = plan.assignment.assignment.candidate_of_slot;
  for (std::size_t m = 0; m < who.size(); ++m)
    assignment.push_back({{"slot", m}, {"initial", who[m]}, {"cost_s", plan.cost(static_cast<Eigen::Index>(m), who[m])}});
  j["assignment"] = assignment;
  j["assignment_cost_s"] = plan.assignment.assignment.total_cost;
  nlohmann::json groups = nlohmann::json::array();
  for (const planning::GroupSchedule& g : plan.groups)
    groups.push_back({{"level", g.level},
                      {"first_module", g.first_module},
                      {"forming_centre_m", {g.forming_centre_m.x(), g.forming_centre_m.y(), g.forming_centre_m.z()}},
                      {"order", g.order},
                      {"approach_s", g.approach_s},
                      {"formed_s", g.formed_s}});
  j["schedule"] = groups;
  nlohmann::json flights = nlohmann::json::array();
  for (const planning::PlannedFlight& f : plan.flights) {
    nlohmann::json knots = nlohmann::json::array();
    for (std::size_t i = 0; i < f.t_s.size(); ++i)
      knots.push_back({f.t_s[i], f.knots[i].x(), f.knots[i].y(), f.knots[i].z(), f.knots[i][3]});
    flights.push_back({{"kind", kind_word(f.kind)},
                       {"body", f.body},
                       {"level", f.level},
                       {"depart_s", f.depart_s},
                       {"arrive_s", f.arrive_s},
                       {"planner", f.planner},
                       {"iterations", f.iterations},
                       {"length_m", f.length_m},
                       {"knots_t_x_y_z_yaw", knots}});
  }
  j["flights"] = flights;
  j["predicted_assembly_time_s"] = plan.predicted_assembly_time_s;
  return j;
}

nlohmann::json plan_summary(const PlannedScenario& p) {
  return {{"predicted_assembly_time_s", p.plan.predicted_assembly_time_s}, {"spares_used", p.spares_used}};
}

}  // namespace ftasim::plan
