// The ftasim/1 schema: which keys each section has, their ranges, and the rules across fields.
#include "tools/scenario/scenario_loader.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <climits>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "assembly/hover_feasibility.h"
#include "engine/body_runtime.h"
#include "engine/printable_text.h"
#include "engine/initial_contacts.h"
#include "engine/input_file.h"
#include "tools/scenario/rotor_commands_csv.h"
#include "tools/scenario/yaml_reader.h"
#include "tools/scenario/yaml_text.h"

namespace ftasim::scenario {
namespace {

// A problem in another file than the scenario (the rotor-commands CSV), with that file's own
// places: passed on as it is, where the scenario's are turned into character columns.
class OtherFileError : public ScenarioError {
 public:
  explicit OtherFileError(const ScenarioError& e) : ScenarioError(e) {}
};

using assembly::LatchMode;

int modules_in(int level) { return 1 << (2 * level); }  // 4^level

std::string number_text(double value) { return fmt::format("{}", value); }

// A length for messages: "12.3 mm" below a metre, "5.100 m" from there.
std::string length_text(double m) {
  return m < 1.0 ? fmt::format("{:.1f} mm", m * 1000.0) : fmt::format("{:.3f} m", m);
}

// Why module ids stop where they do, for range messages.
std::string module_count_note(int level) {
  const int total = modules_in(level);
  return fmt::format("a level-{} assembly has {} module{}", level, total, total == 1 ? "" : "s");
}

// Physical ranges (docs/scenarios.md states them): generous enough for anything a researcher
// might build, from an insect-sized module to a 100 m one, finite and far enough from zero that
// every derived quantity (mass, inertia, allocation, time step) stays finite and regular in
// double precision. 1e300 m or 1e-300 m would be read as numbers and give inertias of inf or 0.
namespace ranges {
constexpr Range kEdge{0.01, 100.0, "m"};
constexpr Range kRotorPlace{0.001, 100.0, "m"};  // rotor_radial_m, rotor_plane_gap_m
constexpr Range kRotorRadius{0.001, 10.0, "m"};
constexpr Range kThrust{1e-12, 1e3, "N/(rad/s)^2"};
constexpr Range kReaction{1e-15, 1e3, "N m/(rad/s)^2"};
constexpr Range kFriction{0.0, 1.0, "N m s/rad"};
constexpr Range kRotorInertia{0.0, 1e3, "kg m^2"};
constexpr Range kMotorLag{0.0, 10.0, "s"};
constexpr Range kSpeedMin{0.0, 1e5, "rad/s"};
constexpr Range kSpeedMax{1.0, 1e5, "rad/s"};
constexpr Range kEfficiency{0.01, 1.0};
constexpr Range kLinearDrag{0.0, 1e4, "N/(m/s)^2"};
constexpr Range kAngularDrag{0.0, 1e4, "N m/(rad/s)^2"};
constexpr Range kPartMass{0.0, 1e4, "kg"};
constexpr double kModuleMinMass_kg = 1e-4;  // the parts together: 0.1 g
constexpr Range kBatterySize{1e-4, 100.0, "m"};
constexpr Range kPlateOffset{-100.0, 100.0, "m"};
constexpr Range kTubeOuter{1e-4, 1.0, "m"};
constexpr Range kTubeInner{0.0, 1.0, "m"};
constexpr Range kYoungsModulus{1e5, 1e13, "Pa"};
constexpr Range kPayloadMass{0.0, 1e4, "kg", true};
// Each coordinate within 5 km: a start anywhere in that cube (8.7 km from the origin at most)
// stays inside the 10 km at which Simulation calls a run diverged.
constexpr Range kPosition{-5000.0, 5000.0, "m"};
constexpr Range kAttitude{-360.0, 360.0, "degrees"};
constexpr Range kHeading{-36000.0, 36000.0, "degrees"};  // waypoint yaw: up to 100 turns, written as turns
constexpr Range kVelocity{-1e3, 1e3, "m/s"};
constexpr Range kAngularVelocity{-1e3, 1e3, "rad/s"};
constexpr Range kLandingSpeed{1e-3, 100.0, "m/s"};
constexpr Range kLandingTilt{0.0, 90.0, "degrees"};
constexpr Range kPhysicsRate{1.0, 1e6, "Hz"};
constexpr Range kSubRate{1e-3, 1e6, "Hz"};  // control_rate_hz, record_rate_hz (which also divide the physics rate)
// Steps of a run: Simulation counts them in an int64 and takes time as steps * dt, exact while
// the count is exactly a double.
constexpr double kMaxSteps = 9007199254740992.0;  // 2^53
constexpr Range kClearance{0.0, 10.0, "m"};
constexpr Range kPlanSpeed{0.01, 20.0, "m/s"};
constexpr Range kPlanAcceleration{0.01, 20.0, "m/s^2"};
constexpr Range kStandoff{0.05, 20.0, "m"};
constexpr Range kSeparation{0.0, 100.0, "m"};
constexpr Range kObstacleSize{0.01, 1000.0, "m"};  // a box's lengths, a cylinder's radius and height
constexpr int kMaxObstacles = 1000;                  // each is a static collider in every shard's world
}  // namespace ranges

void read_geometry(MapReader& m, assembly::GeometrySpec& g) {
  m.read("submodule_edge_m", g.submodule_edge_m, ranges::kEdge);
  m.read("rotor_radial_m", g.rotor_radial_m, ranges::kRotorPlace);
  m.read("rotor_plane_gap_m", g.rotor_plane_gap_m, ranges::kRotorPlace);
}

void read_rotor(MapReader& m, assembly::RotorSpec& r) {
  m.read("radius_m", r.radius_m, ranges::kRotorRadius);
  m.read("k_thrust_N_per_rad2s2", r.k_thrust_N_per_rad2s2, ranges::kThrust);
  m.read("k_drag_Nm_per_rad2s2", r.k_drag_Nm_per_rad2s2, ranges::kReaction);
  m.read("k_friction_Nm_s_per_rad", r.k_friction_Nm_s_per_rad, ranges::kFriction);
  m.read("inertia_kgm2", r.inertia_kgm2, ranges::kRotorInertia);
  m.read("motor_time_constant_s", r.motor_time_constant_s, ranges::kMotorLag);
  const bool has_min = m.read("speed_min_rad_s", r.speed_min_rad_s, ranges::kSpeedMin);
  const bool has_max = m.read("speed_max_rad_s", r.speed_max_rad_s, ranges::kSpeedMax);
  m.read("efficiency", r.efficiency, ranges::kEfficiency);
  if (const auto spin = m.get("spin")) {
    const std::vector<Value> items = spin->items(4, "integers");
    for (std::size_t k = 0; k < 4; ++k) {
      const std::int64_t s = items[k].integer(INT64_MIN, INT64_MAX);
      if (s != 1 && s != -1) items[k].expected("1 or -1");
      r.spin[k] = static_cast<int>(s);
    }
  }
  m.finish();  // a misspelt speed key is the likelier mistake than the check below
  if (!(r.speed_max_rad_s > r.speed_min_rad_s)) {
    // Point at the one the file wrote; when it wrote both, at the maximum.
    if (has_max)
      m.expected("speed_max_rad_s", "a number greater than speed_min_rad_s (" + number_text(r.speed_min_rad_s) + ")");
    if (has_min)
      m.expected("speed_min_rad_s", "a number less than speed_max_rad_s (" + number_text(r.speed_max_rad_s) + ")");
  }
}

void read_drag(MapReader& m, assembly::DragSpec& d) {
  m.read("linear_N_per_m2s2", d.linear_N_per_m2s2, ranges::kLinearDrag);
  m.read("angular_Nm_per_rad2s2", d.angular_Nm_per_rad2s2, ranges::kAngularDrag);
}

void read_parts(MapReader& m, assembly::PartsSpec& p) {
  for (const auto& [key, mass] : {std::pair{"motor_kg", &p.motor_kg}, std::pair{"propeller_kg", &p.propeller_kg},
                                   std::pair{"esc_kg", &p.esc_kg}, std::pair{"arm_mounts_kg", &p.arm_mounts_kg},
                                   std::pair{"tube_kg", &p.tube_kg}, std::pair{"connectors_kg", &p.connectors_kg},
                                   std::pair{"battery_kg", &p.battery_kg}, std::pair{"electronics_kg", &p.electronics_kg},
                                   std::pair{"wiring_kg", &p.wiring_kg}})
    m.read(key, *mass, ranges::kPartMass);
  m.read("battery_size_m", p.battery_size_m, ranges::kBatterySize);
  m.read("plate_offset_m", p.plate_offset_m, ranges::kPlateOffset);
  m.finish();
  // Counts as in PHYSICS.md 1b: motors, propellers and ESCs 4 each, 24 tubes.
  const double total = 4 * (p.motor_kg + p.propeller_kg + p.esc_kg) + p.arm_mounts_kg + 24 * p.tube_kg +
                       p.connectors_kg + p.battery_kg + p.electronics_kg + p.wiring_kg;
  if (!(total >= ranges::kModuleMinMass_kg))
    m.fail(fmt::format("the module's parts weigh {} kg in total: a module weighs at least {} kg (0.1 g)", number_text(total),
                       bound_text(ranges::kModuleMinMass_kg)));
}

void read_latch(MapReader& m, assembly::LatchSpec& l) {
  m.read("mass_kg", l.mass_kg, ranges::kPartMass);
  m.read("mode", l.mode, {{"auto", LatchMode::Auto}, {"on", LatchMode::On}, {"off", LatchMode::Off}});
}

void read_tube(MapReader& m, assembly::TubeSpec& t) {
  const bool has_outer = m.read("outer_diameter_m", t.outer_diameter_m, ranges::kTubeOuter);
  const bool has_inner = m.read("inner_diameter_m", t.inner_diameter_m, ranges::kTubeInner);
  m.read("youngs_modulus_Pa", t.youngs_modulus_Pa, ranges::kYoungsModulus);
  m.finish();
  if (!(t.inner_diameter_m < t.outer_diameter_m)) {
    if (has_inner)
      m.expected("inner_diameter_m", "a number less than outer_diameter_m (" + number_text(t.outer_diameter_m) + ")");
    if (has_outer)
      m.expected("outer_diameter_m", "a number greater than inner_diameter_m (" + number_text(t.inner_diameter_m) + ")");
  }
}

void read_module(MapReader& m, assembly::ModuleSpec& spec) {
  m.section("geometry", [&](MapReader& r) { read_geometry(r, spec.geometry); });
  m.section("rotor", [&](MapReader& r) { read_rotor(r, spec.rotor); });
  m.section("drag", [&](MapReader& r) { read_drag(r, spec.drag); });
  m.section("parts", [&](MapReader& r) { read_parts(r, spec.parts); });
  m.section("latch", [&](MapReader& r) { read_latch(r, spec.latch); });
  m.section("tube", [&](MapReader& r) { read_tube(r, spec.tube); });
}

// A self-assembly module's known faults: a list of {k, mode: off|degraded, factor}, each rotor
// once. They must leave the module able to hover alone (the hover LP of `analyze hover --level
// 0`): a lone Tetracopter has four rotors for the four hover equations, so one rotor off leaves
// it none to spare, and the planner flies every module alone before it docks.
std::vector<KnownFault> read_known_faults(const Value& list, const assembly::ModuleSpec& module) {
  std::vector<KnownFault> faults;
  for (const Value& item : list.items()) {
    MapReader m(item);
    const std::optional<Value> k = m.get("k"), mode = m.get("mode"), factor = m.get("factor");
    m.finish();
    KnownFault f;
    f.k = static_cast<int>((k ? *k : m.require("k")).integer(0, 3, "a module has rotors 0..3"));
    for (const KnownFault& other : faults)
      if (other.k == f.k) k->fail(fmt::format("rotor {} is listed twice", f.k));
    if (mode) {
      if (mode->node().IsScalar() && mode->node().Scalar() == "stuck")
        mode->fail("a module's known faults are off or degraded (a rotor stuck from the start is not planned for)");
      f.mode = mode->choice({std::pair{"off", FaultMode::Off}, std::pair{"degraded", FaultMode::Degraded}});
    }
    if (factor && f.mode != FaultMode::Degraded) m.fail("factor", "factor is for mode: degraded");
    if (factor) f.factor = factor->number_between(0.0, 1.0);
    faults.push_back(f);
  }
  if (!faults.empty()) {
    assembly::HoverProblem p = assembly::fault_analysis_problem(module, 0);
    std::vector<int> off;
    for (const KnownFault& f : faults) {
      if (f.mode == FaultMode::Off) off.push_back(f.k);
      else p.max_thrust_N[static_cast<std::size_t>(f.k)] *= f.factor;
    }
    if (!assembly::hover_feasibility(p, off).feasible)
      list.fail("with these faults the module cannot hover alone (analyze hover --level 0), and each module flies alone "
                "before it docks: a lone Tetracopter has four rotors for its four hover equations, none to spare");
  }
  return faults;
}

void read_goal(MapReader& m, GoalSpec& g) {
  m.read("position_m", g.position_m, ranges::kPosition);
  m.read("yaw_deg", g.yaw_deg, ranges::kAttitude);
}

void read_assembly(MapReader& m, AssemblySpec& a) {
  m.read("level", a.level, 0, kMaxLevel);
  m.read("representation", a.representation,
         {{"collapsed", Representation::Collapsed}, {"links", Representation::Links}});
  if (m.has("goal")) {
    a.goal.emplace();
    m.section("goal", [&](MapReader& r) { read_goal(r, *a.goal); });
  }
  m.finish();
  if (a.goal && a.level < 1) m.fail("goal", "a self-assembly needs a target of level 1 or more (assembly.level)");
}

// `scatter`: how many modules, in which box, how far apart. Random sequential placement of disks
// jams near 55 % of the area covered; a box whose area the modules' separation disks would
// cover by more than half is refused here rather than failing at some seeds only.
void read_scatter(MapReader& m, ScatterSpec& sc, int level, const assembly::ModuleSpec& module) {
  sc.count = modules_in(level);
  // The replay holds 4^kMaxLevel modules at most: spares count too.
  m.read("count", sc.count, modules_in(level), std::min(4 * modules_in(level) + 64, modules_in(kMaxLevel)),
         fmt::format("at least the target's modules, at most {} with spares", modules_in(kMaxLevel)));
  std::optional<Value> box = m.get("box");
  m.read("min_separation_m", sc.min_separation_m, ranges::kSeparation);
  m.read("on_ground", sc.on_ground, {{"true", true}, {"false", false}});
  const std::optional<Value> faulty = m.get("faulty");
  m.finish();
  if (faulty) {
    int total = 0;
    for (const Value& item : faulty->items()) {
      MapReader g(item);
      const std::optional<Value> count = g.get("count"), faults = g.get("faults");
      g.finish();
      ScatterSpec::Faulty f;
      if (count) f.count = static_cast<int>(count->integer(1, sc.count, "at most the scatter's count"));
      f.faults = read_known_faults(faults ? *faults : g.require("faults"), module);
      total += f.count;
      if (total > sc.count)
        (count ? *count : item).fail(fmt::format("the faulty groups hold {} modules, more than the {} drawn", total, sc.count));
      sc.faulty.push_back(f);
    }
  }
  if (!box) m.require("box");
  MapReader b(*box);
  b.read("min_m", sc.min_m, ranges::kPosition);
  b.read("max_m", sc.max_m, ranges::kPosition);
  b.finish();
  if (!b.has("min_m")) b.require("min_m");
  if (!b.has("max_m")) b.require("max_m");
  for (int k = 0; k < 3; ++k) {
    if (k == 2 && sc.on_ground) continue;  // on the ground the height is where a module rests
    if (!(sc.min_m[k] < sc.max_m[k]))
      b.expected("max_m", fmt::format("a corner above min_m in every coordinate{} ({} is not above {})",
                                      sc.on_ground ? " but z (on_ground: true)" : "", number_text(sc.max_m[k]),
                                      number_text(sc.min_m[k])));
  }
  const double area = (sc.max_m[0] - sc.min_m[0]) * (sc.max_m[1] - sc.min_m[1]);
  const double disks = sc.count * 0.25 * 3.141592653589793 * sc.min_separation_m * sc.min_separation_m;
  if (disks > 0.5 * area)
    m.fail("box", fmt::format("{} modules at least {} m apart need a box of at least {} m^2 ({} m^2 given): their "
                              "separation disks may cover half of it at most",
                              sc.count, number_text(sc.min_separation_m), number_text(std::ceil(2.0 * disks)), number_text(area)));
}

// The planner's settings (self-assembly only).
void read_planning(MapReader& m, PlanningSpec& p, const DockingSpec& docking) {
  m.read("planner", p.planner, {{"rrtconnect", Planner::RrtConnect}, {"rrtstar", Planner::RrtStar}});
  m.read("iterations", p.iterations, 1, 10000000, "OMPL iterations per query");
  m.read("clearance_m", p.clearance_m, ranges::kClearance);
  m.read("max_speed_m_s", p.max_speed_m_s, ranges::kPlanSpeed);
  m.read("max_acceleration_m_s2", p.max_acceleration_m_s2, ranges::kPlanAcceleration);
  double standoff = docking.standoff_m;
  if (m.read("standoff_m", standoff, ranges::kStandoff)) p.standoff_m = standoff;
  m.read("approach_speed_m_s", p.approach_speed_m_s, NumberRule::Positive);
  m.finish();
  if (!(p.approach_speed_m_s < docking.capture_closing_speed_m_s))
    m.expected("approach_speed_m_s", fmt::format("a speed below docking.capture_closing_speed_m_s ({} m/s)",
                                                 number_text(docking.capture_closing_speed_m_s)));
}

// `obstacles`: static boxes and vertical cylinders of the field. Each must reach above the ground
// (one wholly under it could never be met, and is likelier a sign error in its centre's z).
std::vector<Obstacle> read_obstacles(MapReader& root) {
  std::vector<Obstacle> out;
  const std::optional<Value> list = root.get("obstacles");
  if (!list) return out;
  const std::vector<Value> items = list->items();
  if (items.size() > static_cast<std::size_t>(ranges::kMaxObstacles))
    list->fail(fmt::format("{} obstacles; at most {} may be given", items.size(), ranges::kMaxObstacles));
  for (const Value& item : items) {
    MapReader m(item);
    const std::optional<Value> shape = m.get("shape"), centre = m.get("centre_m"), size = m.get("size_m"),
                               yaw = m.get("yaw_deg"), radius = m.get("radius_m"), height = m.get("height_m");
    m.finish();
    Obstacle o;
    o.shape = (shape ? *shape : m.require("shape")).choice({std::pair{"box", ObstacleShape::Box}, std::pair{"cylinder", ObstacleShape::Cylinder}});
    o.centre_m = (centre ? *centre : m.require("centre_m")).numbers<3>(ranges::kPosition);
    // The other shape's keys are a mistake, not something to ignore.
    const auto not_for = [&](const std::optional<Value>& key, const char* name) {
      if (key) m.fail(name, fmt::format("a {} has no `{}` (a box: centre_m, size_m, yaw_deg; a cylinder: centre_m, radius_m, height_m)",
                                        o.shape == ObstacleShape::Box ? "box" : "cylinder", name));
    };
    double top_m = 0.0;
    if (o.shape == ObstacleShape::Box) {
      not_for(radius, "radius_m");
      not_for(height, "height_m");
      o.size_m = (size ? *size : m.require("size_m")).numbers<3>(ranges::kObstacleSize);
      if (yaw) o.yaw_deg = yaw->number_in(ranges::kAttitude);
      top_m = o.centre_m[2] + 0.5 * o.size_m[2];
    } else {
      not_for(size, "size_m");
      not_for(yaw, "yaw_deg");
      o.radius_m = (radius ? *radius : m.require("radius_m")).number_in(ranges::kObstacleSize);
      o.height_m = (height ? *height : m.require("height_m")).number_in(ranges::kObstacleSize);
      top_m = o.centre_m[2] + 0.5 * o.height_m;
    }
    if (!(top_m > 0.0))
      m.fail("centre_m", fmt::format("the obstacle lies wholly under the ground (its top at z = {} m); its centre_m is "
                                     "its middle, e.g. z = half its height for one standing on the ground",
                                     number_text(top_m)));
    out.push_back(o);
  }
  return out;
}

// A body's scripted reference. Omitted fields are filled in from the body's start (so that the
// resolved file shows them and the Spec needs no "unset"): position_m from its position_m,
// yaw_deg from its yaw, rpy_deg as [0, 0, its yaw].
std::vector<Waypoint> read_waypoints(const Value& list, const InitialBody& body) {
  std::vector<Waypoint> waypoints;
  for (const Value& item : list.items()) {
    MapReader m(item);
    // Every key looked up before any is read, so that a misspelt key is reported first.
    const std::optional<Value> t = m.get("t_s"), position = m.get("position_m"), yaw = m.get("yaw_deg"),
                               rpy = m.get("rpy_deg"), land = m.get("land");
    m.finish();
    Waypoint w;
    if (land) w.land = land->choice<bool>({{"true", true}, {"false", false}});
    const Value t_value = t ? *t : m.require("t_s");
    w.t_s = t_value.number(NumberRule::NonNegative);
    if (!waypoints.empty() && !(w.t_s > waypoints.back().t_s))
      t_value.expected(fmt::format("a time after the previous waypoint's {} s", number_text(waypoints.back().t_s)));
    w.position_m = position ? position->numbers<3>(ranges::kPosition) : body.position_m;
    w.yaw_deg = yaw ? yaw->number_in(ranges::kHeading) : body.rpy_deg[2];
    w.rpy_deg = {0.0, 0.0, body.rpy_deg[2]};
    if (rpy) {
      const std::vector<Value> angles = rpy->items(3, "numbers");
      w.rpy_deg[0] = angles[0].number_between(-90.0, 90.0);  // beyond, the Z-Y-X angles are ambiguous
      w.rpy_deg[1] = angles[1].number_between(-90.0, 90.0);
      w.rpy_deg[2] = angles[2].number_in(ranges::kHeading);
    }
    waypoints.push_back(w);
  }
  return waypoints;
}

std::string module_range_text(int lo, int hi) {
  return lo == hi ? fmt::format("module {}", lo) : fmt::format("modules {}..{}", lo, hi);
}

// Where a body starts when the file does not say: above the origin, its lowest point (in its
// attitude) 1 m above the ground. From the fractal's geometry, so that it holds at every level
// and size (a centre at 1 m put assemblies of level 4 and up partly under the ground).
constexpr double kDefaultClearance_m = 1.0;
std::array<double, 3> default_position_m(const assembly::ModuleSpec& module, int level, const std::array<double, 3>& rpy_deg) {
  return {0.0, 0.0, kDefaultClearance_m - engine::lowest_point_below_centre_m(module, level, rpy_deg)};
}

// A body's position_m: as given, or the default start. On the ground, its height is where its
// lowest collider touches: position_m may then be [x, y], and a z it gives must be that height
// (as the resolved file writes it), so that no number in the file is silently replaced.
std::array<double, 3> start_position_m(const std::optional<Value>& position, const assembly::ModuleSpec& module,
                                       const InitialBody& body) {
  if (!body.on_ground)
    return position ? position->numbers<3>(ranges::kPosition) : default_position_m(module, body.level, body.rpy_deg);
  const double rest_z = engine::resting_centre_height_m(module, body.level, body.rpy_deg);
  if (!position) return {0.0, 0.0, rest_z};
  const bool two = position->node().IsSequence() && position->node().size() == 2;
  if (two) {
    const std::array<double, 2> xy = position->numbers<2>(ranges::kPosition);
    return {xy[0], xy[1], rest_z};
  }
  const std::vector<Value> items = position->items();
  if (items.size() != 3) position->expected("a list of 2 numbers [x, y] (on_ground: true) or 3");
  const std::array<double, 3> p = position->numbers<3>(ranges::kPosition);
  if (std::abs(p[2] - rest_z) > 1e-3)
    items[2].fail(fmt::format("with on_ground: true the body rests with its centre at z = {} m (its lowest collider on "
                              "the ground); give position_m as [x, y]",
                              number_text(rest_z)));
  return {p[0], p[1], rest_z};
}

// The bodies at the start: aligned blocks of modules that together make the assembly once each.
// `places` gets where each body is reported (its position_m, else its entry).
std::vector<InitialBody> read_initial(MapReader& root, const assembly::ModuleSpec& module, int assembly_level,
                                      bool goal, bool scatter, std::vector<Place>& places) {
  const std::optional<Value> list = root.get("initial");
  if (scatter) {
    if (list) root.fail("initial", "give the modules either in `initial` or by `scatter`, not both");
    return {};
  }
  if (!list && goal) root.fail("initial", "a self-assembly (assembly.goal) lists its modules in `initial` or draws them by `scatter`");
  if (!list) {
    InitialBody whole;
    whole.level = assembly_level;
    whole.position_m = default_position_m(module, assembly_level, whole.rpy_deg);
    places = {root.place()};
    return {whole};
  }
  const std::vector<Value> items = list->items();
  if (static_cast<int>(items.size()) > modules_in(kMaxLevel))  // spares count too: the replay holds 4^kMaxLevel modules
    list->fail(fmt::format("{} bodies; at most {} modules, spares included, may fly", items.size(), modules_in(kMaxLevel)));
  // With a goal every entry is one module, and there may be more than the target needs (spares).
  // Without one, spares may be listed too: single modules with the ids after the target's
  // (4^level on, as a plan writes the modules it leaves out), each once.
  const int target = modules_in(assembly_level);
  const int total = std::max(target, goal ? static_cast<int>(items.size()) : target + static_cast<int>(items.size()));
  std::vector<int> owner(static_cast<std::size_t>(total), -1);  // which body holds each module
  std::vector<InitialBody> bodies;
  for (std::size_t i = 0; i < items.size(); ++i) {
    MapReader m(items[i]);
    InitialBody body;
    m.read("level", body.level, 0, goal ? 0 : assembly_level,
           goal ? "a self-assembly's modules start apart: level 0" : "the assembly's level");
    if (const std::optional<Value> first = m.get("first_module")) {
      if (first->node().IsScalar() && first->node().Scalar() == "free") {
        if (!goal) first->fail("`free` needs assembly.goal: the planner assigns the slots of a self-assembly");
        body.free_slot = true;
        body.first_module = -1;
      } else {
        // With a goal a module is pinned to a slot of the target; a spare's id is the plan's.
        body.first_module = static_cast<int>(
            goal ? first->integer(0, target - 1, module_count_note(assembly_level) + "; or write `free`")
                 : first->integer(0, total - 1, module_count_note(assembly_level) + ", then the spares' ids"));
      }
    }
    const std::optional<Value> position = m.get("position_m");
    m.read("on_ground", body.on_ground, {{"true", true}, {"false", false}});
    m.read("rpy_deg", body.rpy_deg, ranges::kAttitude);
    m.read("velocity_m_s", body.velocity_m_s, ranges::kVelocity);
    m.read("angular_velocity_rad_s", body.angular_velocity_rad_s, ranges::kAngularVelocity);
    m.read("guidance", body.guidance, {{"position", Guidance::Position}, {"attitude", Guidance::Attitude}});
    m.read("path", body.path,
           {{"steps", Path::Steps}, {"linear", Path::Linear}, {"smooth", Path::Smooth}, {"spline", Path::Spline}});
    const std::optional<Value> waypoints = m.get("waypoints");  // read below, once the body's keys are known good
    const std::optional<Value> known = m.get("faults");
    m.finish();  // before the block checks: a misspelt "level" would make them misleading
    if (known) {
      if (!goal) known->fail("a module's own faults are a self-assembly's (assembly.goal); otherwise use the `faults` section");
      body.faults = read_known_faults(*known, module);
    }
    if (body.path == Path::Spline && body.guidance == Guidance::Attitude)
      m.fail("path", "a spline path flies positions and yaw: it needs `guidance: position`");
    const int size = modules_in(body.level);
    if (body.free_slot) {
      body.position_m = start_position_m(position, module, body);
      if (waypoints && !waypoints->items().empty()) m.fail("waypoints", "a module the planner flies (first_module: free) has no waypoints of its own");
      bodies.push_back(body);
      places.push_back(m.place("position_m"));
      continue;
    }
    if (body.first_module >= target && body.level != 0)
      m.expected("level", fmt::format("0: module {} is beyond the target's modules 0..{}, so it is a spare, a single module",
                                      body.first_module, target - 1));
    if (body.first_module % size != 0)  // aligned and below total, so the whole block fits
      m.expected("first_module", fmt::format("a multiple of {} (a level-{} body starts at a multiple of 4^{})",
                                             size, body.level, body.level));
    for (int id = body.first_module; id < body.first_module + size; ++id) {
      const int other = owner[static_cast<std::size_t>(id)];
      if (other < 0) {
        owner[static_cast<std::size_t>(id)] = static_cast<int>(i);
        continue;
      }
      // Aligned blocks are nested or apart: the shared modules are the smaller of the two blocks.
      const InitialBody& o = bodies[static_cast<std::size_t>(other)];
      const int lo = std::max(body.first_module, o.first_module);
      const int hi = std::min(body.first_module + size, o.first_module + modules_in(o.level)) - 1;
      m.fail("first_module", fmt::format("{} already {} to initial[{}]", module_range_text(lo, hi),
                                         lo == hi ? "belongs" : "belong", other));
    }
    body.position_m = start_position_m(position, module, body);
    if (waypoints) body.waypoints = read_waypoints(*waypoints, body);
    bodies.push_back(body);
    places.push_back(m.place("position_m"));
  }
  if (goal) {
    if (static_cast<int>(items.size()) < modules_in(assembly_level))
      list->fail(fmt::format("a level-{} self-assembly needs at least {} modules, {} listed", assembly_level,
                             modules_in(assembly_level), items.size()));
    return bodies;  // the planner gives the free ones the ids nobody took
  }
  for (int id = 0; id < target; ++id)
    if (owner[static_cast<std::size_t>(id)] < 0)
      list->fail(fmt::format("module {} is in no initial body "
                             "(every module of the level-{} assembly, 0..{}, must be in one)",
                             id, assembly_level, target - 1));
  // The spares' ids follow the target's without a gap.
  int spares = 0;
  while (target + spares < total && owner[static_cast<std::size_t>(target + spares)] >= 0) ++spares;
  if (target + spares > modules_in(kMaxLevel))
    list->fail(fmt::format("{} modules with the spares; at most {} may fly (the replay holds that many)", target + spares,
                           modules_in(kMaxLevel)));
  for (int id = target + spares; id < total; ++id)
    if (owner[static_cast<std::size_t>(id)] >= 0)
      MapReader(items[static_cast<std::size_t>(owner[static_cast<std::size_t>(id)])])
          .fail("first_module", fmt::format("spare module {} after module {}: the spares' ids follow the target's ({}..) "
                                            "without a gap, so module {} is missing",
                                            id, target + spares - 1, target, target + spares));
  return bodies;
}

std::vector<Payload> read_payloads(MapReader& root, int assembly_level) {
  std::vector<Payload> payloads;
  const std::optional<Value> list = root.get("payloads");
  if (!list) return payloads;
  const int total = modules_in(assembly_level);
  const std::vector<Value> items = list->items();
  for (std::size_t i = 0; i < items.size(); ++i) {
    MapReader m(items[i]);
    // Every key looked up before any is required, so that "mas_kg" is reported as a misspelling
    // rather than as a missing mass_kg.
    const std::optional<Value> name = m.get("name"), mass = m.get("mass_kg"), module = m.get("module"),
                               vertex = m.get("vertex");
    m.finish();
    Payload p;
    p.name = (name ? *name : m.require("name")).text(true);
    for (std::size_t j = 0; j < payloads.size(); ++j)
      if (payloads[j].name == p.name)
        m.fail("name", fmt::format("duplicate payload name {} (first in payloads[{}])", quote(p.name), j));
    p.mass_kg = (mass ? *mass : m.require("mass_kg")).number_in(ranges::kPayloadMass);
    p.module = static_cast<int>(
        (module ? *module : m.require("module")).integer(0, total - 1, module_count_note(assembly_level)));
    if (vertex)
      p.vertex = vertex->choice({std::pair{"p1", 1}, std::pair{"p2", 2}, std::pair{"p3", 3}, std::pair{"p4", 4}});
    payloads.push_back(p);
  }
  return payloads;
}

// Rotor faults. Times within the 2^53-step horizon (a fault later than the flight never
// happens, which is not an error: a continued run may be longer); rotors by flat id 4 m + k.
constexpr Range kFaultTime{0.0, 1e9, "s"};
constexpr Range kFaultDelay{0.0, 1e6, "s", true};

// `spares`: modules listed beyond the target (initial), whose rotors follow the target's.
std::vector<FaultSpec> read_faults(MapReader& root, const assembly::ModuleSpec& module, int assembly_level, int spares) {
  std::vector<FaultSpec> faults;
  const std::optional<Value> list = root.get("faults");
  if (!list) return faults;
  const int modules = modules_in(assembly_level) + spares, rotors = 4 * modules;
  for (const Value& item : list->items()) {
    MapReader m(item);
    // Every key looked up first, so that a misspelling is reported before a rule across keys.
    const std::optional<Value> t = m.get("t_s"), from = m.get("from_s"), to = m.get("to_s"), flat = m.get("rotors"),
                               module_key = m.get("module"), k = m.get("k"), random = m.get("random"),
                               mode = m.get("mode"), speed = m.get("speed_rad_s"), factor = m.get("factor"),
                               detection = m.get("detection"), delay = m.get("delay_s");
    m.finish();
    FaultSpec f;
    // When: t_s, or a window from_s .. to_s.
    if (t && (from || to)) m.fail(from ? "from_s" : "to_s", "give either t_s or from_s and to_s, not both");
    if (t) {
      f.t_s = t->number_in(kFaultTime);
    } else if (from || to) {
      f.random_time = true;
      f.from_s = (from ? *from : m.require("from_s")).number_in(kFaultTime);
      const Value to_value = to ? *to : m.require("to_s");
      f.to_s = to_value.number_in(kFaultTime);
      if (!(f.to_s >= f.from_s)) to_value.expected(fmt::format("a time not before from_s ({} s)", number_text(f.from_s)));
    } else {
      m.require("t_s");  // the usual case named in the message
    }
    // Which rotors: exactly one of rotors, module (with or without k), random.
    if (k && !module_key) m.fail("k", "k picks a rotor of `module`: give module too");
    const int picks = (flat ? 1 : 0) + (module_key ? 1 : 0) + (random ? 1 : 0);
    if (picks == 0) m.require("rotors");
    if (picks > 1)
      m.fail(random ? "random" : "module", "give one of rotors, module (with k for one of its rotors) and random");
    const std::string rotor_note =
        spares == 0 ? fmt::format("a level-{} assembly has {} rotors, 4 per module", assembly_level, rotors)
                    : fmt::format("a level-{} assembly and {} spare{} have {} rotors, 4 per module", assembly_level, spares,
                                  spares == 1 ? "" : "s", rotors);
    if (flat) {
      f.pick = FaultPick::Rotors;
      const std::vector<Value> ids = flat->items();
      if (ids.empty()) flat->fail("expected a list of at least one rotor index, got an empty list");
      for (const Value& id : ids) {
        const int r = static_cast<int>(id.integer(0, rotors - 1, rotor_note));
        if (std::find(f.rotors.begin(), f.rotors.end(), r) != f.rotors.end())
          id.fail(fmt::format("rotor {} is listed twice", r));
        f.rotors.push_back(r);
      }
    } else if (module_key) {
      f.module = static_cast<int>(module_key->integer(
          0, modules - 1, spares == 0 ? module_count_note(assembly_level) : module_count_note(assembly_level) + ", then the spares"));
      f.pick = k ? FaultPick::ModuleRotor : FaultPick::Module;
      if (k) f.k = static_cast<int>(k->integer(0, 3, "a module has rotors 0..3"));
    } else if (random) {
      f.pick = FaultPick::Random;
      f.random = static_cast<int>(random->integer(1, rotors, rotor_note));
    }
    // What: the mode and its own keys.
    if (mode) f.mode = mode->choice({std::pair{"off", FaultMode::Off}, std::pair{"stuck", FaultMode::Stuck},
                                     std::pair{"degraded", FaultMode::Degraded}});
    if (speed && f.mode != FaultMode::Stuck) m.fail("speed_rad_s", "speed_rad_s is for mode: stuck");
    if (factor && f.mode != FaultMode::Degraded) m.fail("factor", "factor is for mode: degraded");
    if (speed) f.speed_rad_s = speed->number_in(Range{0.0, module.rotor.speed_max_rad_s, "rad/s (module.rotor.speed_max_rad_s)"});
    if (factor) f.factor = factor->number_between(0.0, 1.0);
    // When the controller learns of it.
    if (detection)
      f.detection = detection->choice({std::pair{"immediate", FaultDetection::Immediate},
                                       std::pair{"delayed", FaultDetection::Delayed},
                                       std::pair{"never", FaultDetection::Never}});
    if (delay && f.detection != FaultDetection::Delayed) m.fail("delay_s", "delay_s is for detection: delayed");
    if (f.detection == FaultDetection::Delayed) f.delay_s = (delay ? *delay : m.require("delay_s")).number_in(kFaultDelay);
    faults.push_back(f);
  }
  return faults;
}

// True when `fast` is an integer multiple (at least 1) of `slow`, within 1e-9 relative.
bool is_multiple(double fast, double slow) {
  const double ratio = fast / slow;
  const double whole = std::round(ratio);
  return whole >= 1.0 && std::abs(ratio - whole) <= 1e-9 * whole;
}

void read_pid(MapReader& m, PidSpec& p) {
  m.read("position_kp_per_s2", p.position_kp_per_s2, NumberRule::Positive);
  m.read("position_kd_per_s", p.position_kd_per_s, NumberRule::Positive);
  m.read("position_ki_per_s3", p.position_ki_per_s3, NumberRule::NonNegative);
  if (const auto tilt = m.get("max_tilt_deg")) p.max_tilt_deg = tilt->number_between(0.0, 90.0);
  m.read("attitude_kp_per_s", p.attitude_kp_per_s, NumberRule::Positive);
  m.read("yaw_kp_per_s", p.yaw_kp_per_s, NumberRule::Positive);
  m.read("max_rate_rad_s", p.max_rate_rad_s, NumberRule::Positive);
  m.read("rate_kp_per_s", p.rate_kp_per_s, NumberRule::Positive);
  m.read("rate_ki_per_s2", p.rate_ki_per_s2, NumberRule::NonNegative);
}

// Bryson's-rule sizes: each weight is 1 / size^2, so a size must be positive (and finite).
void read_lqr(MapReader& m, LqrSpec& q) {
  m.read("position_m", q.position_m, NumberRule::Positive);
  m.read("velocity_m_s", q.velocity_m_s, NumberRule::Positive);
  m.read("tilt_deg", q.tilt_deg, NumberRule::Positive);
  m.read("yaw_deg", q.yaw_deg, NumberRule::Positive);
  m.read("rate_deg_s", q.rate_deg_s, NumberRule::Positive);
  m.read("thrust_fraction", q.thrust_fraction, NumberRule::Positive);
  m.read("torque_fraction", q.torque_fraction, NumberRule::Positive);
}

void read_controller(MapReader& m, ControllerSpec& c) {
  m.read("type", c.type, {{"pid", ControllerType::Pid}, {"lqr", ControllerType::Lqr}});
  m.section("pid", [&](MapReader& r) { read_pid(r, c.pid); });
  m.section("lqr", [&](MapReader& r) { read_lqr(r, c.lqr); });
}

// Every docking threshold is a positive number; the cross-field rules keep the envelopes nested
// (the latch gate inside the capture envelope, the capture envelope inside the release gap, the
// stand-off beyond it). A rule that fails points at the key the file wrote; when it wrote both,
// at the one that should be the smaller.
void read_docking(MapReader& m, DockingSpec& d) {
  const bool has_capture_gap = m.read("capture_gap_m", d.capture_gap_m, NumberRule::Positive);
  m.read("capture_lateral_m", d.capture_lateral_m, NumberRule::Positive);
  const bool has_capture_attitude = m.read("capture_attitude_deg", d.capture_attitude_deg, NumberRule::Positive);
  m.read("capture_closing_speed_m_s", d.capture_closing_speed_m_s, NumberRule::Positive);
  m.read("capture_rate_deg_s", d.capture_rate_deg_s, NumberRule::Positive);
  m.read("pull", d.pull, {{"constraint", PullModel::Constraint}, {"wrench", PullModel::Wrench}});
  m.read("pull_force_N", d.pull_force_N, NumberRule::Positive);
  m.read("pull_torque_Nm", d.pull_torque_Nm, NumberRule::Positive);
  m.read("pull_frequency_rad_s", d.pull_frequency_rad_s, NumberRule::Positive);
  m.read("pull_damping_ratio", d.pull_damping_ratio, NumberRule::Positive);
  const bool has_latch_gap = m.read("latch_gap_m", d.latch_gap_m, NumberRule::Positive);
  const bool has_latch_attitude = m.read("latch_attitude_deg", d.latch_attitude_deg, NumberRule::Positive);
  m.read("latch_speed_m_s", d.latch_speed_m_s, NumberRule::Positive);
  m.read("latch_hold_s", d.latch_hold_s, NumberRule::Positive);
  m.read("capture_timeout_s", d.capture_timeout_s, NumberRule::Positive);
  const bool has_release_gap = m.read("release_gap_m", d.release_gap_m, NumberRule::Positive);
  const bool has_standoff = m.read("standoff_m", d.standoff_m, NumberRule::Positive);
  m.read("approach_speed_m_s", d.approach_speed_m_s, NumberRule::Positive);
  m.finish();  // a misspelt key first: it would make the rules below misleading
  struct Rule {
    const char* small_key;
    double small;
    bool has_small;
    const char* large_key;
    double large;
    bool has_large;
  };
  for (const Rule& r : {Rule{"latch_gap_m", d.latch_gap_m, has_latch_gap, "capture_gap_m", d.capture_gap_m,
                             has_capture_gap},
                        Rule{"latch_attitude_deg", d.latch_attitude_deg, has_latch_attitude, "capture_attitude_deg",
                             d.capture_attitude_deg, has_capture_attitude},
                        Rule{"capture_gap_m", d.capture_gap_m, has_capture_gap, "release_gap_m", d.release_gap_m,
                             has_release_gap},
                        Rule{"release_gap_m", d.release_gap_m, has_release_gap, "standoff_m", d.standoff_m,
                             has_standoff}}) {
    if (r.small < r.large) continue;
    if (r.has_small)
      m.expected(r.small_key, fmt::format("a number less than {} ({})", r.large_key, number_text(r.large)));
    if (r.has_large)
      m.expected(r.large_key, fmt::format("a number greater than {} ({})", r.small_key, number_text(r.small)));
  }
}

// The rotor-commands CSV named under `key`, relative to the scenario file's folder unless absolute.
RotorCommandTable read_rotor_commands_key(const Value& key, const std::string& scenario_file, int assembly_level) {
  const std::string written = key.text(true);
  const std::filesystem::path as_written(written);
  const std::string path = as_written.is_absolute()
                               ? written
                               : (std::filesystem::path(scenario_file).parent_path() / as_written).string();
  std::string text;
  if (const auto problem = read_file_text(path, text, engine::kMaxCsvBytes, "a rotor-commands CSV"))
    key.fail(problem->words(path));
  try {
    return parse_rotor_commands(text, path, written, 4 * static_cast<std::size_t>(modules_in(assembly_level)));
  } catch (const ScenarioError& e) {
    throw OtherFileError(e);
  }
}

void read_sim(MapReader& m, SimSpec& s, const std::string& scenario_file, int assembly_level) {
  m.read("duration_s", s.duration_s, NumberRule::Positive);
  const bool has_physics = m.read("physics_rate_hz", s.physics_rate_hz, ranges::kPhysicsRate);
  const bool has_control = m.read("control_rate_hz", s.control_rate_hz, ranges::kSubRate);
  const bool has_record = m.read("record_rate_hz", s.record_rate_hz, ranges::kSubRate);
  if (const auto seed = m.get("seed")) s.seed = seed->seed();
  m.read("landing_speed_m_s", s.landing_speed_m_s, ranges::kLandingSpeed);
  m.read("landing_tilt_deg", s.landing_tilt_deg, ranges::kLandingTilt);
  m.read("stop_on_crash", s.stop_on_crash, {{"true", true}, {"false", false}});
  const std::optional<Value> rotor_commands = m.get("rotor_commands");
  m.finish();
  for (const auto& [key, rate, has_rate] : {std::tuple{"control_rate_hz", s.control_rate_hz, has_control},
                                            std::tuple{"record_rate_hz", s.record_rate_hz, has_record}}) {
    if (is_multiple(s.physics_rate_hz, rate)) continue;
    if (has_rate)
      m.expected(key, fmt::format("a rate that divides physics_rate_hz ({}) a whole number of times",
                                  number_text(s.physics_rate_hz)));
    if (has_physics)
      m.expected("physics_rate_hz", fmt::format("a whole multiple of {} ({})", key, number_text(rate)));
  }
  // Simulation runs llround(duration_s * physics_rate_hz) steps (at least one), counted in an
  // int64, at time steps / physics_rate_hz: a count below one step would still run one, and one
  // beyond 2^53 is no longer exact (beyond 2^63 it overflows: 1e16 s ran one step and said ok).
  // With physics_rate_hz in range, the default duration is 10 to 1e7 steps: only a duration_s
  // the file gives can break these.
  const double steps = s.duration_s * s.physics_rate_hz;
  if (steps < 1.0 - 1e-9)
    m.expected("duration_s", fmt::format("a duration of at least one physics step ({} s at physics_rate_hz {})",
                                         number_text(1.0 / s.physics_rate_hz), number_text(s.physics_rate_hz)));
  if (steps > ranges::kMaxSteps)
    m.expected("duration_s", fmt::format("a duration of at most 2^53 physics steps ({} s at physics_rate_hz {}), so that "
                                         "the step count and the time stay exact",
                                         number_text(ranges::kMaxSteps / s.physics_rate_hz), number_text(s.physics_rate_hz)));
  if (rotor_commands) s.rotor_commands = read_rotor_commands_key(*rotor_commands, scenario_file, assembly_level);
}

// Factors of the true plant over the nominal model (`uncertainty`): positive, within 10 either way.
constexpr Range kPlantFactor{0.1, 10.0, "", false};
constexpr Range kWindSpeed{-100.0, 100.0, "m/s"};

// `uncertainty.modules`: entry i for module i, at most one per module of the target and its spares.
void read_uncertainty(MapReader& m, UncertaintySpec& u, int modules) {
  if (const std::optional<Value> list = m.get("modules")) {
    const std::vector<Value> items = list->items();
    if (static_cast<int>(items.size()) > modules)
      list->fail(fmt::format("{} entries for {} module{}: at most one per module", items.size(), modules, modules == 1 ? "" : "s"));
    for (const Value& item : items) {
      MapReader e(item);
      ModuleUncertainty mu;
      e.read("thrust_factor", mu.thrust_factor, kPlantFactor);
      e.read("torque_factor", mu.torque_factor, kPlantFactor);
      e.read("motor_time_constant_factor", mu.motor_time_constant_factor, kPlantFactor);
      e.finish();
      u.modules.push_back(mu);
    }
  }
  m.finish();
}

void read_wind(MapReader& m, WindSpec& w) {
  m.read("velocity_m_s", w.velocity_m_s, kWindSpeed);
  m.finish();
}

void read_outputs(MapReader& m, OutputsSpec& o) {
  m.read("dir", o.dir, true);
  m.read("latch_loads", o.latch_loads, {{"true", true}, {"false", false}});
}

Scenario read_root(const YAML::Node& root_node, const std::string& file) {
  Scenario s;
  s.source = file;
  // A file name may hold any bytes; the name goes into JSON outputs and the replay, which are UTF-8.
  s.name = engine::printable(std::filesystem::path(file).stem().string());
  MapReader root(Value(root_node, "", file, place_of(root_node)));
  // The format first: a file of another version should not be judged by this one's keys.
  const std::optional<Value> format = root.get("format");
  if (format && !(format->node().IsScalar() && format->node().Scalar() == kFormat))
    format->fail(fmt::format("expected {}, got {}", quote(kFormat), format->shown()));
  // Then unknown sections, before reading any: a misspelt "asembly" would otherwise show up as
  // a wrong level in `initial`, and "fromat" as a missing format. Every section listed here is
  // read below (the loader test reads a file that has them all).
  for (const char* key : {"name", "description", "module", "assembly", "initial", "scatter", "obstacles", "payloads",
                          "faults", "uncertainty", "wind", "controller", "docking", "planning", "sim", "outputs"})
    root.has(key);
  root.finish();
  root.require("format");
  root.read("name", s.name);
  root.read("description", s.description);
  root.section("module", [&](MapReader& m) { read_module(m, s.module); });
  root.section("assembly", [&](MapReader& m) { read_assembly(m, s.assembly); });
  std::vector<Place> body_places;
  if (root.has("scatter")) {
    if (!s.assembly.goal) root.fail("scatter", "`scatter` places the modules of a self-assembly: it needs assembly.goal");
    s.scatter.emplace();
    root.section("scatter", [&](MapReader& m) { read_scatter(m, *s.scatter, s.assembly.level, s.module); });
  }
  s.initial = read_initial(root, s.module, s.assembly.level, s.assembly.goal.has_value(), s.scatter.has_value(), body_places);
  s.obstacles = read_obstacles(root);
  // A self-assembly's module ids are the planner's: payloads and faults by module id do not
  // apply to it.
  s.payloads = read_payloads(root, s.assembly.level);
  int spares = 0;  // a scripted scenario's modules beyond the target (a goal's are the planner's)
  if (!s.assembly.goal)
    for (const InitialBody& b : s.initial) spares += b.first_module >= modules_in(s.assembly.level) ? 1 : 0;
  s.faults = read_faults(root, s.module, s.assembly.level, spares);
  if (s.assembly.goal)
    for (const auto& [key, given] : {std::pair{"payloads", !s.payloads.empty()}, std::pair{"faults", !s.faults.empty()}})
      if (given)
        root.fail(key, fmt::format("`{}` names modules by id, which a self-assembly's planner assigns (assembly.goal)", key));
  // Per module by id: the target's modules and the spares listed (a goal's: the target's, by the
  // slot the planner gives each).
  root.section("uncertainty", [&](MapReader& m) { read_uncertainty(m, s.uncertainty, modules_in(s.assembly.level) + spares); });
  root.section("wind", [&](MapReader& m) { read_wind(m, s.wind); });
  root.section("controller", [&](MapReader& m) { read_controller(m, s.controller); });
  root.section("docking", [&](MapReader& m) { read_docking(m, s.docking); });
  if (root.has("planning") && !s.assembly.goal)
    root.fail("planning", "the planner's settings need assembly.goal (a self-assembly)");
  root.section("planning", [&](MapReader& m) { read_planning(m, s.planning, s.docking); });
  root.section("sim", [&](MapReader& m) { read_sim(m, s.sim, file, s.assembly.level); });
  if (spares > 0 && !s.sim.rotor_commands.empty())
    root.fail("sim", fmt::format("sim.rotor_commands gives the target's {} rotors; with {} spare module{} listed in "
                                 "`initial` there are more: fly spares with the controller",
                                 4 * modules_in(s.assembly.level), spares, spares == 1 ? "" : "s"));
  root.section("outputs", [&](MapReader& m) { read_outputs(m, s.outputs); });
  root.finish();
  // Whether an LQR exists depends on the weights and on each body together (a spread of about
  // 1e4 between the Bryson sizes already puts slow modes too near the imaginary axis to
  // separate): design it here, so that a hopeless set of weights is an error at its key.
  // A module the planner places gets its slot later; its body is the same wherever it goes, so
  // the checks below compile it under its entry's index.
  std::optional<Scenario> with_slots;  // a copy only when some module is free
  for (std::size_t b = 0; b < s.initial.size(); ++b)
    if (s.initial[b].free_slot) {
      if (!with_slots) with_slots = s;
      with_slots->initial[b].first_module = static_cast<int>(b);
    }
  const Scenario& placed = with_slots ? *with_slots : s;
  if (s.controller.type == ControllerType::Lqr)
    for (std::size_t b = 0; b < s.initial.size(); ++b) {
      try {
        engine::design_body_lqr(placed, engine::compile_body(placed, placed.initial[b]));
      } catch (const std::invalid_argument& e) {
        root.fail("controller", fmt::format("the LQR weights give no stabilising gain for initial[{}] ({}); bring the "
                                            "controller.lqr sizes closer together",
                                            b, e.what()));
      }
    }
  // Last, as the simulation would build them: bodies inside the ground or each other would fly
  // on from there (a body 5 m under the ground flew "ok" under it).
  const std::vector<engine::InitialOverlap> overlaps = engine::initial_overlaps(placed);
  if (!overlaps.empty()) {
    const engine::InitialOverlap& o = overlaps.front();
    const Place where = body_places[static_cast<std::size_t>(o.body)];
    const std::string allowed = fmt::format("{} mm", engine::kInitialOverlapTolerance_m * 1000.0);
    const std::string message =
        o.other == engine::kGround
            ? fmt::format("starts {} into the ground: its lowest point is at z = {} m, and a body may start touching the "
                          "ground (z = 0) but not more than {} into it; raise position_m[2] by at least {}",
                          length_text(o.depth_m), fmt::format("{:.4f}", o.lowest_z_m), allowed,
                          length_text(o.depth_m - engine::kInitialOverlapTolerance_m))
        : o.other == engine::kObstacle
            ? fmt::format("starts against obstacles[{}] (its collider {} into it): a body may not start touching an "
                          "obstacle, which a flying body strikes at once; move it at least {} away",
                          o.obstacle, length_text(o.depth_m), length_text(o.depth_m + 0.001))
            : fmt::format("starts {} inside initial[{}]: bodies may start touching (as in their slots) but not more than "
                          "{} into each other",
                          length_text(o.depth_m), o.other, allowed);
    throw ScenarioError(file, where.line, where.column, fmt::format("initial[{}]", o.body), message);
  }
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name) {
  check_scenario_text(yaml_text, source_name);
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(yaml_text);
  } catch (const YAML::Exception& e) {
    throw yaml_syntax_error(e, yaml_text, source_name);
  }
  if (documents.empty())
    throw ScenarioError(source_name, 0, 0, "", fmt::format("the file is empty (it must at least say format: {})", kFormat));
  const TextPlaces places(yaml_text);
  // yaml-cpp's marks count bytes; messages count characters, as an editor does.
  const auto in_characters = [&](const ScenarioError& e) {
    return ScenarioError(e.file, e.line, e.line > 0 ? places.character_column(e.line, e.column) : 0, e.path, e.message);
  };
  if (documents.size() > 1) {
    const Place where = place_of(documents[1]);
    throw in_characters(ScenarioError(source_name, where.line, where.column, "",
                                      "a second YAML document: a scenario file holds one (remove the \"---\")"));
  }
  const YAML::Node& root = documents[0];
  try {
    if (!root.IsMap()) Value(root, "", source_name, place_of(root)).expected("a map of sections at the top of the file");
    return read_root(root, source_name);
  } catch (const OtherFileError&) {
    throw;  // its places are the other file's own
  } catch (const ScenarioError& e) {
    throw in_characters(e);
  }
}

Scenario load_scenario(const std::string& path) {
  std::string text;
  if (const auto problem = read_file_text(path, text, engine::kMaxScenarioBytes, "a scenario file"))
    throw ScenarioError(path, 0, 0, "", problem->words());
  return parse_scenario(text, path);
}

}  // namespace ftasim::scenario
