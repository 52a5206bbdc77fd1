// `ftasim analyze ...`: the assembly's static figures (inertia, rotor disks, truss topology and forces, hover linearisation) as a table or JSON.
#include <algorithm>
#include <cstdint>
#include <span>
#include <cmath>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "assembly/assembly_mass.h"
#include "assembly/control_margin.h"
#include "assembly/disks.h"
#include "assembly/fatal_failures.h"
#include "assembly/gravity.h"
#include "assembly/hover_feasibility.h"
#include "assembly/linearization.h"
#include "assembly/module_geometry.h"
#include "assembly/tetra3d.h"
#include "assembly/truss.h"
#include "assembly/truss_loads.h"
#include "assembly/truss_solve.h"
#include "assembly/tube_section.h"
#include "tools/cli/commands.h"
#include "tools/render/egl_context.h"
#include "tools/render/frame_sink.h"
#include "tools/render/png_file.h"
#include "tools/render/renderer.h"
#include "tools/render/truss_scene.h"
#include "tools/output/json_eigen.h"
#include "engine/body_model.h"
#include "engine/linearize.h"
#include "engine/scenario.h"
#include "tools/scenario/scenario_loader.h"

namespace ftasim::cli {

namespace {

using nlohmann::json;

// Flags every analyze verb shares.
struct AnalyzeOptions {
  std::optional<int> level;
  std::string scenario_path;
  bool json = false;
  // analyze hover
  std::string failed;                         // comma-separated flat rotor indices
  std::optional<double> mass_kg;              // instead of the assembly's own
  std::optional<double> rotor_max_thrust_N;   // the paper's identical rotors
  // analyze faults
  std::int64_t node_limit = assembly::FatalBudget{}.node_limit;
  std::optional<double> time_limit_s;
  // analyze truss
  std::string truss_case = "rest";
  double payload_kg = 0.0;
  std::string render_png;  // --render: the truss drawn, members coloured by force
};

// The module parameters and level to analyse: the scenario's when one is given, else the defaults.
struct AnalyzeInput {
  assembly::ModuleSpec module;
  int level = 0;
};

AnalyzeInput resolve(const AnalyzeOptions& o) {
  AnalyzeInput in;
  if (!o.scenario_path.empty()) {
    const scenario::Scenario s = scenario::load_scenario(o.scenario_path);
    in.module = s.module;
    in.level = s.assembly.level;
  } else if (!o.level) {
    throw CLI::RequiredError("--level (or --scenario, whose assembly.level is used)");
  }
  if (o.level) in.level = *o.level;
  return in;
}

// Tables show rounding residues (1e-18 where symmetry makes a value zero) as 0; JSON keeps them.
double shown(double x, double scale) { return std::abs(x) < 1e-12 * scale ? 0.0 : x; }

void print_row(const char* label, const Eigen::Vector3d& v, double scale) {
  fmt::print("{:<28}{:>14.6e} {:>14.6e} {:>14.6e}\n", label, shown(v.x(), scale), shown(v.y(), scale),
             shown(v.z(), scale));
}

void print_matrix(const char* label, const Eigen::Matrix3d& m) {
  const double scale = m.cwiseAbs().maxCoeff();
  for (int r = 0; r < 3; ++r) print_row(r == 0 ? label : "", m.row(r).transpose(), scale);
}

int analyze_inertia(const AnalyzeOptions& o) {
  const AnalyzeInput in = resolve(o);
  const assembly::AssemblyMass am = assembly::assembly_mass(in.module, in.level);
  const double circumradius = assembly::module_geometry(in.module).module_circumradius_m;
  if (o.json) {
    json j;
    j["level"] = in.level;
    j["modules"] = am.modules;
    j["rotors"] = 4 * am.modules;
    j["latch"] = am.latch;
    j["mass_kg"] = am.total.mass_kg;
    j["com_m"] = output::vector_json(am.total.com_m);
    j["inertia_kgm2"] = output::matrix_json(am.total.inertia_kgm2);
    j["module_mass_kg"] = am.module.mass_kg;
    j["module_com_m"] = output::vector_json(am.module.com_m);
    j["module_inertia_kgm2"] = output::matrix_json(am.module.inertia_kgm2);
    j["module_circumradius_m"] = circumradius;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print("{}-assembly: {} modules, {} rotors, latch hardware {}\n", in.level, am.modules, 4 * am.modules,
             am.latch ? "on" : "off");
  fmt::print("{:<28}{:.6f}\n", "mass [kg]", am.total.mass_kg);
  print_row("centre of mass [m]", am.total.com_m, circumradius);
  print_matrix("inertia about com [kg m^2]", am.total.inertia_kgm2);
  fmt::print("{:<28}{:.6f}\n", "module mass [kg]", am.module.mass_kg);
  print_matrix("module inertia [kg m^2]", am.module.inertia_kgm2);
  fmt::print("{:<28}{:.6f}\n", "module circumradius [m]", circumradius);
  fmt::print("(centre of mass relative to the assembly's geometric centre; world axes)\n");
  return kExitOk;
}

int analyze_disks(const AnalyzeOptions& o) {
  const AnalyzeInput in = resolve(o);
  const assembly::DiskReport r = assembly::disk_report(in.module, in.level);
  if (o.json) {
    json j;
    j["level"] = r.level;
    j["rotors"] = r.rotors;
    j["overlapping_pairs"] = r.overlapping_pairs;
    j["touching_pairs"] = r.touching_pairs;
    j["disk_area_over_base_area"] = r.disk_area_over_base_area;
    j["prop_overlapping_pairs"] = r.prop_overlapping_pairs;
    j["prop_touching_pairs"] = r.prop_touching_pairs;
    j["prop_disk_area_over_base_area"] = r.prop_disk_area_over_base_area;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print("{}-assembly: {} rotors, disks projected on the horizontal plane\n", r.level, r.rotors);
  fmt::print("{:<34}{:>12}{:>12}{:>14}\n", "", "overlapping", "touching", "area / base");
  fmt::print("{:<34}{:>12}{:>12}{:>14.6f}\n", "submodule base incircles", r.overlapping_pairs, r.touching_pairs,
             r.disk_area_over_base_area);
  fmt::print("{:<34}{:>12}{:>12}{:>14.6f}\n", "propellers at the rotor hubs", r.prop_overlapping_pairs,
             r.prop_touching_pairs, r.prop_disk_area_over_base_area);
  return kExitOk;
}

int analyze_topology(const AnalyzeOptions& o) {
  const AnalyzeInput in = resolve(o);
  const assembly::Truss truss = assembly::assembly_truss(in.module.geometry.submodule_edge_m, in.level);
  const assembly::TopologyReport r = assembly::truss_topology(truss, in.level);
  if (o.json) {
    json j;
    j["level"] = r.level;
    j["tetrahedra"] = r.tetrahedra;
    j["members"] = r.members;
    j["joints"] = r.joints;
    j["statically_determinate"] = r.statically_determinate;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print("{}-assembly as a pin-jointed truss of submodule edges\n", r.level);
  fmt::print("{:<26}{}\n{:<26}{}\n{:<26}{}\n", "tetrahedra", r.tetrahedra, "members", r.members, "joints", r.joints);
  fmt::print("{:<26}{} (members + 6 = {}, 3 x joints = {})\n", "statically determinate",
             r.statically_determinate ? "yes" : "no", r.members + 6, 3 * r.joints);
  return kExitOk;
}

int analyze_linearize(const AnalyzeOptions& o) {
  const AnalyzeInput in = resolve(o);
  // The bare assembly as the engine compiles it (no payloads), so that the analytic model and the
  // finite differences of the engine's dynamics describe one and the same body.
  scenario::Scenario s;
  s.module = in.module;
  s.assembly.level = in.level;
  scenario::InitialBody body;
  body.level = in.level;
  const engine::BodyModel model = engine::compile_body(s, body);
  const engine::LinearizationCheck c = engine::check_hover_linearization(model, in.module);
  const assembly::HoverLinearization& lin = c.analytic;
  const Eigen::VectorXd& w0 = lin.hover.speed_rad_s;
  if (o.json) {
    json j;
    j["level"] = in.level;
    j["hover_rotor_speed_rad_s"] = std::vector<double>(w0.data(), w0.data() + w0.size());
    j["A"] = output::matrix_json(lin.A);
    j["B"] = output::matrix_json(lin.B);
    j["max_rel_diff"] = c.max_rel_diff;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print("{}-assembly: {} rotors, {:.6f} kg; hover at the minimum-norm F = w^2 (allocator, preferred 0){}\n",
             in.level, w0.size(), model.mass_kg(), lin.hover.feasible ? "" : " -- NOT FEASIBLE");
  fmt::print("{:<34}{:>12.4f} {:>12.4f} {:>12.4f}  (min, mean, max)\n", "hover rotor speed [rad/s]", w0.minCoeff(),
             w0.mean(), w0.maxCoeff());
  fmt::print("{:<34}{:>12.3e} N, {:.3e} N m\n", "hover residual (thrust, torque)", lin.hover.residual(0),
             lin.hover.residual.tail<3>().norm());
  fmt::print("state [x y z phi theta psi u v w p q r]: com position (world), Z-Y-X Euler angles, body velocity, body rates\n");
  fmt::print("A (12 x 12), nonzero entries d(row)/dt per unit column:\n");
  const double a_scale = lin.A.cwiseAbs().maxCoeff();
  for (int r = 0; r < assembly::kStates; ++r)
    for (int col = 0; col < assembly::kStates; ++col)
      if (std::abs(lin.A(r, col)) > 1e-12 * a_scale)
        fmt::print("  d{:<6}/ d{:<6}{:>16.6e}\n", assembly::state_name(r), assembly::state_name(col), lin.A(r, col));
  fmt::print("B (12 x {}) per rad/s of rotor speed, rows with nonzero entries (min, max over rotors):\n", lin.B.cols());
  const double b_scale = lin.B.cwiseAbs().maxCoeff();
  for (int r = 0; r < assembly::kStates; ++r) {
    const auto row = lin.B.row(r);
    const auto nonzero = (row.array().abs() > 1e-12 * b_scale).count();
    if (nonzero == 0) continue;
    fmt::print("  d{:<6}{:>8} nonzero {:>16.6e} {:>16.6e}\n", assembly::state_name(r), nonzero, row.minCoeff(), row.maxCoeff());
  }
  fmt::print("{:<40}{:.3e}\n", "max_rel_diff (engine FD vs analytic)", c.max_rel_diff);
  return kExitOk;
}

// A finite number in [lo, hi] (CLI11's Range lets NaN through: its comparisons are false).
CLI::Validator finite_in(double lo, double hi, const char* unit) {
  return CLI::Validator(
      [lo, hi, unit](std::string& text) -> std::string {
        double value = 0.0;
        if (CLI::detail::lexical_cast(text, value) && std::isfinite(value) && value >= lo && value <= hi) return {};
        return fmt::format("expected a number from {} to {} {}, got {}", lo, hi, unit, text);
      },
      "NUMBER");
}

// --failed 0,5,10: distinct flat rotor indices of a rotor set of `rotors`.
std::vector<int> parse_failed(const std::string& text, int rotors) {
  std::vector<int> out;
  if (text.empty()) return out;
  std::size_t at = 0;
  for (;;) {
    const std::size_t comma = text.find(',', at);
    const std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    std::size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size() || item.find_first_not_of("0123456789") != std::string::npos)
      throw CLI::ValidationError("--failed", fmt::format("expected comma-separated rotor indices such as 0,5,10, got \"{}\"", item));
    if (v >= rotors)
      throw CLI::ValidationError("--failed", fmt::format("rotor {} does not exist: the assembly has rotors 0..{}", v, rotors - 1));
    if (std::find(out.begin(), out.end(), static_cast<int>(v)) != out.end())
      throw CLI::ValidationError("--failed", fmt::format("rotor {} is listed twice", v));
    out.push_back(static_cast<int>(v));
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return out;
}

// The fault analysis's rotor set: PHYSICS.md's fault model (no lower speed bound, section 1b),
// the assembly's own mass or --mass-kg, frame-loss bounds or --rotor-max-thrust-N's identical rotors.
struct FaultInput {
  AnalyzeInput in;
  std::vector<assembly::Rotor> rotors;
  double mass_kg = 0;
  assembly::HoverProblem problem;
};

FaultInput fault_input(const AnalyzeOptions& o) {
  FaultInput f;
  f.in = resolve(o);
  f.rotors = assembly::assembly_rotors(f.in.module, f.in.level);
  f.mass_kg = o.mass_kg ? *o.mass_kg : assembly::assembly_mass(f.in.module, f.in.level).total.mass_kg;
  f.problem = assembly::fault_analysis_problem(f.in.module, f.in.level, f.mass_kg, o.rotor_max_thrust_N ? *o.rotor_max_thrust_N : 0.0);
  return f;
}

// The exact margin visits every triple of rotors: up to level 3 (2.7 million triples, about 1 s);
// beyond, the certified interval of assembly::control_margin_bounds.
constexpr int kExactMarginLevel = 3;

struct MarginReport {
  std::optional<double> exact;
  double lower = 0, upper = 0;
};

MarginReport margin_report(const FaultInput& f, std::span<const int> failed, const assembly::HoverReserves* reserves) {
  MarginReport m;
  if (f.in.level <= kExactMarginLevel) {
    m.exact = m.lower = m.upper = assembly::control_margin(f.problem, failed);
  } else {
    const assembly::MarginBounds b = assembly::control_margin_bounds(f.problem, failed, {}, reserves);
    m.lower = b.lower;
    m.upper = b.upper;
  }
  return m;
}

void put_margin(json& j, const char* exact_key, const char* lower_key, const char* upper_key, const MarginReport& m) {
  j[exact_key] = m.exact ? json(*m.exact) : json(nullptr);
  j[lower_key] = m.lower;
  j[upper_key] = m.upper;
}

int analyze_hover(const AnalyzeOptions& o) {
  const FaultInput f = fault_input(o);
  const int n = static_cast<int>(f.rotors.size());
  const std::vector<int> failed = parse_failed(o.failed, n);
  const assembly::HoverFeasibility h = assembly::hover_feasibility(f.problem, failed);
  const assembly::HoverReserves r = assembly::hover_reserves(f.problem, failed, h);
  const MarginReport margin = margin_report(f, failed, h.feasible ? &r : nullptr);
  if (o.json) {
    json j;
    j["level"] = f.in.level;
    j["rotors"] = n;
    j["mass_kg"] = f.mass_kg;
    j["failed"] = failed;
    j["feasible"] = h.feasible;
    put_margin(j, "control_margin", "control_margin_lower", "control_margin_upper", margin);
    j["reserves"] = {{"thrust_up_N", r.thrust_up_N}, {"thrust_down_N", r.thrust_down_N}, {"roll_Nm", r.roll_Nm},
                     {"pitch_Nm", r.pitch_Nm}, {"yaw_Nm", r.yaw_Nm}};
    j["rotor_thrust_N"] = h.feasible ? json(h.thrust_N) : json(nullptr);
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print("{}-assembly: {} rotors, {:.6f} kg, {} failed{}: hover {}\n", f.in.level, n, f.mass_kg, failed.size(),
             o.rotor_max_thrust_N ? fmt::format(" (identical rotors of {} N)", *o.rotor_max_thrust_N) : "",
             h.feasible ? "feasible" : "NOT feasible");
  if (margin.exact)
    fmt::print("{:<28}{:>12.6f}  (available control authority index, N and N m mixed)\n", "control margin", *margin.exact);
  else
    fmt::print("{:<28}{:>12.6f} to {:.6f}  (certified interval of the available control authority index)\n",
               "control margin", margin.lower, margin.upper);
  if (!h.feasible) return kExitOk;
  fmt::print("{:<28}{:>12.6f} N up, {:.6f} N down\n", "thrust reserve", r.thrust_up_N, r.thrust_down_N);
  fmt::print("{:<28}{:>12.6f} {:>12.6f} {:>12.6f}  (roll, pitch, yaw; the smaller direction)\n", "torque reserve [N m]",
             r.roll_Nm, r.pitch_Nm, r.yaw_Nm);
  return kExitOk;
}

// The most nodes --node-limit allows: the branch and bound keeps up to one open cell (64 bytes)
// per node, so 50 million is about 3 GB at worst.
constexpr std::int64_t kMaxNodeLimit = 50'000'000;

// Level 1 (16 rotors) by exhaustive search over failure sets with the symmetry reduction; larger
// sets by the facet-normal pass (exact up to 256 rotors) or its bounds.
constexpr int kExhaustiveMaxRotors = 16;

int analyze_faults(const AnalyzeOptions& o) {
  const FaultInput f = fault_input(o);
  const int n = static_cast<int>(f.rotors.size());
  assembly::FatalSearch search;
  if (n <= kExhaustiveMaxRotors) {
    const auto symmetries = assembly::hover_symmetries(f.problem);
    search = assembly::exhaustive_min_fatal(f.problem, symmetries, n);
  } else {
    assembly::FatalBudget budget;
    budget.node_limit = o.node_limit;
    budget.time_limit_s = o.time_limit_s ? *o.time_limit_s : 0.0;
    search = assembly::min_fatal_failures(f.problem, budget);
  }
  // The healthy margin: the search's own (the facet pass visits every facet; beyond it, the
  // interval analyze hover gives), or, after the exhaustive search, exact from the facets.
  MarginReport healthy;
  if (std::isnan(search.healthy_margin_lower)) {
    healthy = margin_report(f, {}, nullptr);
  } else {
    healthy.lower = search.healthy_margin_lower;
    healthy.upper = search.healthy_margin_upper;
    if (healthy.lower == healthy.upper && f.in.level <= kExactMarginLevel) healthy.exact = healthy.lower;
  }
  if (o.json) {
    json j;
    j["level"] = f.in.level;
    j["rotors"] = n;
    j["mass_kg"] = f.mass_kg;
    j["min_fatal"] = search.upper_bound;
    j["example_fatal_set"] = search.example_fatal_set;
    j["lower_bound"] = search.lower_bound;
    j["upper_bound"] = search.upper_bound;
    j["proven"] = search.proven;
    j["lower_bound_by"] = search.lower_bound_by;
    j["nodes"] = search.nodes;
    j["time_limited"] = search.time_limited;
    put_margin(j, "control_margin_healthy", "control_margin_healthy_lower", "control_margin_healthy_upper", healthy);
    json geometry = json::array();
    for (int i = 0; i < n; ++i) {
      const assembly::Rotor& r = f.rotors[static_cast<std::size_t>(i)];
      geometry.push_back({{"index", i},
                          {"module", i / 4},
                          {"position_m", output::vector_json(r.pos_m)},
                          {"spin", r.spin},
                          {"efficiency", r.efficiency},
                          {"max_thrust_N", f.problem.max_thrust_N[static_cast<std::size_t>(i)]},
                          {"yaw_per_thrust_m", f.problem.per_thrust(3, i)}});
    }
    j["rotors_geometry"] = geometry;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print("{}-assembly: {} rotors, {:.6f} kg{}\n", f.in.level, n, f.mass_kg,
             o.rotor_max_thrust_N ? fmt::format(", identical rotors of {} N", *o.rotor_max_thrust_N) : "");
  if (search.proven)
    fmt::print("{:<28}{}  (proved by {})\n", "minimum fatal failures", search.upper_bound, search.lower_bound_by);
  else
    fmt::print("{:<28}{} to {}  (lower bound by {}{})\n", "minimum fatal failures", search.lower_bound, search.upper_bound,
               search.lower_bound_by, search.time_limited ? "; cut short by --time-limit-s" : "");
  std::string set;
  for (const int j : search.example_fatal_set) set += fmt::format("{}{}", set.empty() ? "" : ",", j);
  fmt::print("{:<28}{}\n", "example fatal set", set.empty() ? "(none: the healthy set cannot hover)" : set);
  if (healthy.exact)
    fmt::print("{:<28}{:>12.6f}\n", "healthy control margin", *healthy.exact);
  else
    fmt::print("{:<28}{:>12.6f} to {:.6f}\n", "healthy control margin", healthy.lower, healthy.upper);
  return kExitOk;
}

// PHYSICS.md section 5: one load case on the assembly's truss, solved (docs/structure.md).
int analyze_truss(const AnalyzeOptions& o) {
  const AnalyzeInput in = resolve(o);
  const assembly::TrussCase which = o.truss_case == "top"       ? assembly::TrussCase::Top
                                    : o.truss_case == "corners" ? assembly::TrussCase::Corners
                                                                : assembly::TrussCase::Rest;
  const double edge_m = in.module.geometry.submodule_edge_m;
  const assembly::Truss truss = assembly::assembly_truss(edge_m, in.level);
  const assembly::TubeSection tube = assembly::tube_section(in.module.tube);
  const assembly::TrussLoadCase load = assembly::truss_load_case(in.module, in.level, truss, which, o.payload_kg);
  assembly::TrussSolution s;
  try {
    const assembly::TrussSolver solver(truss, tube.axial_stiffness_N, assembly::base_supports(truss, in.level),
                                       assembly::fractal_elimination_order(truss, in.level));
    s = solver.solve(load.joint_load_N);
  } catch (const assembly::TrussError& e) {
    std::cerr << "ftasim analyze truss: " << e.what() << '\n';
    return kExitFailure;
  }
  int tension_at = -1, compression_at = -1;
  double max_tension = 0.0, max_compression = 0.0;
  for (std::size_t m = 0; m < s.axial_force_N.size(); ++m) {
    const double n = s.axial_force_N[m];
    if (n > max_tension) max_tension = n, tension_at = static_cast<int>(m);
    if (-n > max_compression) max_compression = -n, compression_at = static_cast<int>(m);
  }
  double max_displacement = 0.0, max_reaction = 0.0;
  for (const auto& u : s.displacement_m) max_displacement = std::max(max_displacement, u.norm());
  for (const auto& r : s.support_reaction_N) max_reaction = std::max(max_reaction, r.norm());
  const double k1 = assembly::euler_buckling_load_N(tube, edge_m, 1.0), k2 = assembly::euler_buckling_load_N(tube, edge_m, 2.0);
  const std::optional<double> margin = max_compression > 0.0 ? std::optional<double>(k2 / max_compression) : std::nullopt;
  if (!o.render_png.empty()) {
    // The picture first: a renderer that cannot run here fails the command before it prints.
    try {
      const render::EglContext context;
      render::Renderer renderer({1280, 720, render::AntiAliasing::Fxaa});
      const render::Scene scene = render::truss_scene(
          truss.joints_m, truss.members, s.axial_force_N,
          fmt::format("{}-assembly truss, case {}, payload {} kg: largest tension {:.1f} N, compression {:.1f} N", in.level,
                      o.truss_case, o.payload_kg, max_tension, max_compression),
          1280, 720);
      render::Image image{1280, 720, {}};
      renderer.draw(scene, image.rgb);
      render::write_png(o.render_png, image);
    } catch (const std::exception& e) {
      std::cerr << "ftasim analyze truss: --render " << o.render_png << ": " << e.what() << '\n';
      return kExitFailure;
    }
  }
  if (o.json) {
    json j;
    j["level"] = in.level;
    j["case"] = o.truss_case;
    j["payload_kg"] = o.payload_kg;
    j["members"] = truss.members.size();
    j["joints"] = truss.joints_m.size();
    j["max_tension_N"] = max_tension;
    j["max_tension_member"] = tension_at;
    j["max_compression_N"] = max_compression;
    j["max_compression_member"] = compression_at;
    j["buckling_load_K1_N"] = k1;
    j["buckling_load_K2_N"] = k2;
    j["min_buckling_margin"] = margin ? json(*margin) : json(nullptr);
    j["max_displacement_m"] = max_displacement;
    j["max_support_reaction_N"] = max_reaction;
    j["hover_feasible"] = load.hover_feasible;
    j["weight_N"] = load.weight_N;
    json nodes = json::array(), bars = json::array(), external = json::array(), reaction = json::array();
    for (std::size_t i = 0; i < truss.joints_m.size(); ++i) {
      nodes.push_back(output::vector_json(truss.joints_m[i]));
      external.push_back(output::vector_json(load.joint_load_N[i]));
      reaction.push_back(output::vector_json(s.support_reaction_N[i]));
    }
    for (const auto& [a, b] : truss.members) bars.push_back({a, b});
    j["nodes_m"] = nodes;
    j["bars"] = bars;
    j["axial_force_N"] = s.axial_force_N;
    j["external_load_N"] = external;
    j["support_reaction_N"] = reaction;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print("{}-assembly truss, case {}, payload {} kg: {} members, {} joints, weight {:.3f} N{}\n", in.level,
             o.truss_case, o.payload_kg, truss.members.size(), truss.joints_m.size(), load.weight_N,
             which == assembly::TrussCase::Rest ? "" : load.hover_feasible ? " (the rotors can hover it)" : " (beyond what the rotors can hover)");
  fmt::print("{:<34}{:>12.4f}  (member {})\n", "largest tension [N]", max_tension, tension_at);
  fmt::print("{:<34}{:>12.4f}  (member {})\n", "largest compression [N]", max_compression, compression_at);
  fmt::print("{:<34}{:>12.4f} / {:.4f}\n", "Euler buckling load K = 1 / 2 [N]", k1, k2);
  if (margin) fmt::print("{:<34}{:>12.4f}\n", "smallest buckling margin (K = 2)", *margin);
  fmt::print("{:<34}{:>12.4e}\n", "largest joint displacement [m]", max_displacement);
  fmt::print("{:<34}{:>12.4e}\n", "largest support reaction [N]", max_reaction);
  return kExitOk;
}

// PHYSICS.md section 7: the 3D-Tetracopter's 256 configurations (docs/tetra3d.md). No level:
// one tetrahedron of the module's edge and rotors.
int analyze_configs(const AnalyzeOptions& o) {
  assembly::ModuleSpec module;
  if (!o.scenario_path.empty()) module = scenario::load_scenario(o.scenario_path).module;
  const assembly::Tetra3dReport r = assembly::tetra3d_report(module);
  const auto signs = [](const std::array<int, 4>& v) {
    std::string out;
    for (const int x : v) out += x > 0 ? '+' : '-';
    return out;
  };
  if (o.json) {
    json j;
    j["configurations"] = r.configurations;
    j["zero_torque"] = r.zero_torque;
    j["usable"] = r.usable;
    json classes = json::array();
    for (const assembly::Tetra3dClass& c : r.classes)
      classes.push_back({{"name", c.name},
                         {"outward_rotors", c.outward_rotors},
                         {"members", c.members},
                         {"lift_over_rotor_thrust", c.equilibrium.lift_over_rotor_thrust},
                         {"hover_axis_body", output::vector_json(c.equilibrium.hover_axis_body)},
                         {"example_outward", signs(c.representative.outward)},
                         {"example_spin", signs(c.representative.spin)},
                         {"thrust_fraction", c.equilibrium.thrust_fraction}});
    j["classes"] = classes;
    std::cout << j.dump(2) << '\n';
    return kExitOk;
  }
  fmt::print("3D-Tetracopter: {} configurations, {} with a zero-torque set of rotor speeds, {} of them usable (net thrust)\n",
             r.configurations, r.zero_torque, r.usable);
  fmt::print("{:<14}{:>9}{:>8}{:>10}   {:<26}{}\n", "class", "outward", "members", "lift / T", "hover axis (body)", "example: outward, spin");
  for (const assembly::Tetra3dClass& c : r.classes) {
    const Eigen::Vector3d& a = c.equilibrium.hover_axis_body;
    fmt::print("{:<14}{:>9}{:>8}{:>10.4f}   [{:+.3f} {:+.3f} {:+.3f}]      {}, {}\n", c.name, c.outward_rotors, c.members,
               c.equilibrium.lift_over_rotor_thrust, a.x(), a.y(), a.z(), signs(c.representative.outward), signs(c.representative.spin));
  }
  return kExitOk;
}

CLI::App* add_verb(CLI::App& analyze, Action& action, const char* name, const char* help,
                   int (*run)(const AnalyzeOptions&), const std::function<void(CLI::App&, AnalyzeOptions&)>& extra = {}) {
  auto options = std::make_shared<AnalyzeOptions>();
  CLI::App* verb = analyze.add_subcommand(name, help);
  verb->add_option("--level", options->level, "assembly level n (4^n modules)")
      ->check(CLI::Range(0, scenario::kMaxLevel));
  verb->add_option("--scenario", options->scenario_path, "use this scenario file's module parameters and level");
  verb->add_flag("--json", options->json, "print one JSON object instead of a table");
  if (extra) extra(*verb, *options);
  verb->callback([&action, options, run] { action = [options, run] { return run(*options); }; });
  return verb;
}

}  // namespace

void add_analyze_commands(CLI::App& app, Action& action) {
  CLI::App* analyze = app.add_subcommand("analyze", "static figures of an assembly (no simulation)");
  analyze->require_subcommand(1);
  add_verb(*analyze, action, "inertia", "mass, centre of mass and inertia of an n-assembly", analyze_inertia);
  add_verb(*analyze, action, "disks", "rotor disks projected on the horizontal plane: overlaps and area ratio",
           analyze_disks);
  add_verb(*analyze, action, "topology", "the assembly as a truss: members, joints, static determinacy",
           analyze_topology);
  const auto fault_flags = [](CLI::App& verb, AnalyzeOptions& o) {
    verb.add_option("--mass-kg", o.mass_kg, "the mass to hold up instead of the assembly's own")
        ->check(finite_in(1e-6, 1e9, "kg"));
    verb.add_option("--rotor-max-thrust-N", o.rotor_max_thrust_N,
                    "identical rotors of this maximum thrust (one reaction ratio k_D / k_T, no frame losses)")
        ->check(finite_in(1e-9, 1e9, "N"));
  };
  add_verb(*analyze, action, "hover",
           "hover feasibility and reserves of an n-assembly with failed rotors (the LP of PHYSICS.md section 6)",
           analyze_hover, [fault_flags](CLI::App& verb, AnalyzeOptions& o) {
             verb.add_option("--failed", o.failed, "failed rotors: comma-separated flat indices 4 module + k, e.g. 0,5,10");
             fault_flags(verb, o);
           });
  add_verb(*analyze, action, "faults",
           "the fewest rotor failures that make hover impossible: exact up to level 3, certified bounds beyond",
           analyze_faults, [fault_flags](CLI::App& verb, AnalyzeOptions& o) {
             fault_flags(verb, o);
             verb.add_option("--node-limit", o.node_limit,
                             "beyond level 3: facet normals and direction cells the bound search may visit (the deterministic budget, default 200000)")
                 ->check(CLI::Range(std::int64_t{1}, kMaxNodeLimit));
             verb.add_option("--time-limit-s", o.time_limit_s,
                             "optional wall-clock cap on that search (its answer then depends on the machine)")
                 ->check(finite_in(1e-3, 1e7, "s"));
           });
  add_verb(*analyze, action, "truss",
           "member forces of the assembly's truss in a load case (PHYSICS.md section 5), buckling margins, displacements",
           analyze_truss, [](CLI::App& verb, AnalyzeOptions& o) {
             verb.add_option("--case", o.truss_case, "rest (on its three bottom corners), top (hovering, payload at the top "
                                                     "vertex) or corners (hovering, payload shared by the bottom corners)")
                 ->check(CLI::IsMember({"rest", "top", "corners"}));
             verb.add_option("--payload-kg", o.payload_kg, "the payload (default 0)")->check(finite_in(0.0, 1e6, "kg"));
             verb.add_option("--render", o.render_png, "also draw the truss to this PNG, members coloured by force (EGL offscreen)");
           });
  add_verb(*analyze, action, "configs",
           "the 3D-Tetracopter's 4^4 rotor configurations (PHYSICS.md section 7): which can hover, in classes, with their lift",
           analyze_configs);
  add_verb(*analyze, action, "linearize",
           "hover linearisation A, B (rotor-speed inputs), checked against finite differences of the engine",
           analyze_linearize);
}

}  // namespace ftasim::cli
