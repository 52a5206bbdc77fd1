// The resolved scenario: a Scenario written out in full in the ftasim/1 schema.
#include "tools/scenario/scenario_writer.h"

#include <fmt/format.h>

#include <array>
#include <cstddef>
#include <filesystem>
#include <system_error>

#include "tools/scenario/yaml_reader.h"

namespace ftasim::scenario {
namespace {

// Builds the text line by line; numbers use fmt's "{}", the shortest form that reads back exact.
class Out {
 public:
  void line(int depth, const std::string& text) {
    text_.append(2 * static_cast<std::size_t>(depth), ' ');
    text_ += text;
    text_ += '\n';
  }
  void number(int depth, const char* key, double value) { line(depth, fmt::format("{}: {}", key, value)); }
  template <class Integer>
  void integer(int depth, const char* key, Integer value) { line(depth, fmt::format("{}: {}", key, value)); }
  void text(int depth, const char* key, const std::string& value) {
    line(depth, fmt::format("{}: {}", key, quote(value)));
  }
  void word(int depth, const char* key, const char* value) { line(depth, fmt::format("{}: {}", key, value)); }
  template <class T, std::size_t N>
  void list(int depth, const char* key, const std::array<T, N>& values) {
    line(depth, fmt::format("{}: [{}]", key, fmt::join(values, ", ")));
  }
  const std::string& str() const { return text_; }

 private:
  std::string text_;
};

// A comment holds one line: anything below a space would end it or make it unreadable.
std::string one_line(std::string text) {
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  return text;
}

const char* latch_mode_word(assembly::LatchMode mode) {
  switch (mode) {
    case assembly::LatchMode::On: return "on";
    case assembly::LatchMode::Off: return "off";
    case assembly::LatchMode::Auto: break;
  }
  return "auto";
}

const char* representation_word(Representation r) { return r == Representation::Links ? "links" : "collapsed"; }

const char* guidance_word(Guidance g) { return g == Guidance::Attitude ? "attitude" : "position"; }

const char* path_word(Path p) {
  return p == Path::Linear ? "linear" : p == Path::Smooth ? "smooth" : p == Path::Spline ? "spline" : "steps";
}

void write_known_faults(Out& o, int depth, const std::vector<KnownFault>& faults) {
  o.line(depth, faults.empty() ? "faults: []" : "faults:");
  for (const KnownFault& f : faults) {
    o.integer(depth + 1, "- k", f.k);
    o.word(depth + 2, "mode", fault_mode_word(f.mode));
    if (f.mode == FaultMode::Degraded) o.number(depth + 2, "factor", f.factor);
  }
}

const char* controller_word(ControllerType c) { return c == ControllerType::Lqr ? "lqr" : "pid"; }

const char* pull_word(PullModel p) { return p == PullModel::Wrench ? "wrench" : "constraint"; }

// The rotor-commands file as an absolute path, so that the resolved file (written elsewhere, in
// the output folder) still finds it: the loader read it relative to the scenario file's folder,
// and the scenario file relative to the working directory, which is this process's. Links and
// ".." are resolved as the system resolves them (weakly_canonical), not by dropping "dir/..".
std::string absolute_commands_path(const Scenario& s) {
  namespace fs = std::filesystem;
  const fs::path written(s.sim.rotor_commands.file);
  const fs::path path = written.is_absolute() ? written : fs::path(s.source).parent_path() / written;
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(path, ec);
  if (!ec) return resolved.string();
  const fs::path absolute = fs::absolute(path, ec);
  return (ec ? path : absolute).lexically_normal().string();
}

void write_controller(Out& o, const ControllerSpec& c) {
  o.line(0, "controller:");
  o.word(1, "type", controller_word(c.type));
  o.line(1, "pid:");
  o.number(2, "position_kp_per_s2", c.pid.position_kp_per_s2);
  o.number(2, "position_kd_per_s", c.pid.position_kd_per_s);
  o.number(2, "position_ki_per_s3", c.pid.position_ki_per_s3);
  o.number(2, "max_tilt_deg", c.pid.max_tilt_deg);
  o.number(2, "attitude_kp_per_s", c.pid.attitude_kp_per_s);
  o.number(2, "yaw_kp_per_s", c.pid.yaw_kp_per_s);
  o.number(2, "max_rate_rad_s", c.pid.max_rate_rad_s);
  o.number(2, "rate_kp_per_s", c.pid.rate_kp_per_s);
  o.number(2, "rate_ki_per_s2", c.pid.rate_ki_per_s2);
  o.line(1, "lqr:");
  o.number(2, "position_m", c.lqr.position_m);
  o.number(2, "velocity_m_s", c.lqr.velocity_m_s);
  o.number(2, "tilt_deg", c.lqr.tilt_deg);
  o.number(2, "yaw_deg", c.lqr.yaw_deg);
  o.number(2, "rate_deg_s", c.lqr.rate_deg_s);
  o.number(2, "thrust_fraction", c.lqr.thrust_fraction);
  o.number(2, "torque_fraction", c.lqr.torque_fraction);
}

void write_docking(Out& o, const DockingSpec& d) {
  o.line(0, "docking:");
  o.number(1, "capture_gap_m", d.capture_gap_m);
  o.number(1, "capture_lateral_m", d.capture_lateral_m);
  o.number(1, "capture_attitude_deg", d.capture_attitude_deg);
  o.number(1, "capture_closing_speed_m_s", d.capture_closing_speed_m_s);
  o.number(1, "capture_rate_deg_s", d.capture_rate_deg_s);
  o.word(1, "pull", pull_word(d.pull));
  o.number(1, "pull_force_N", d.pull_force_N);
  o.number(1, "pull_torque_Nm", d.pull_torque_Nm);
  o.number(1, "pull_frequency_rad_s", d.pull_frequency_rad_s);
  o.number(1, "pull_damping_ratio", d.pull_damping_ratio);
  o.number(1, "latch_gap_m", d.latch_gap_m);
  o.number(1, "latch_attitude_deg", d.latch_attitude_deg);
  o.number(1, "latch_speed_m_s", d.latch_speed_m_s);
  o.number(1, "latch_hold_s", d.latch_hold_s);
  o.number(1, "capture_timeout_s", d.capture_timeout_s);
  o.number(1, "release_gap_m", d.release_gap_m);
  o.number(1, "standoff_m", d.standoff_m);
  o.number(1, "approach_speed_m_s", d.approach_speed_m_s);
}

void write_module(Out& o, const assembly::ModuleSpec& m) {
  o.line(0, "module:");
  o.line(1, "geometry:");
  o.number(2, "submodule_edge_m", m.geometry.submodule_edge_m);
  o.number(2, "rotor_radial_m", m.geometry.rotor_radial_m);
  o.number(2, "rotor_plane_gap_m", m.geometry.rotor_plane_gap_m);
  o.line(1, "rotor:");
  o.number(2, "radius_m", m.rotor.radius_m);
  o.number(2, "k_thrust_N_per_rad2s2", m.rotor.k_thrust_N_per_rad2s2);
  o.number(2, "k_drag_Nm_per_rad2s2", m.rotor.k_drag_Nm_per_rad2s2);
  o.number(2, "k_friction_Nm_s_per_rad", m.rotor.k_friction_Nm_s_per_rad);
  o.number(2, "inertia_kgm2", m.rotor.inertia_kgm2);
  o.number(2, "motor_time_constant_s", m.rotor.motor_time_constant_s);
  o.number(2, "speed_min_rad_s", m.rotor.speed_min_rad_s);
  o.number(2, "speed_max_rad_s", m.rotor.speed_max_rad_s);
  o.list(2, "efficiency", m.rotor.efficiency);
  o.list(2, "spin", m.rotor.spin);
  o.line(1, "drag:");
  o.list(2, "linear_N_per_m2s2", m.drag.linear_N_per_m2s2);
  o.list(2, "angular_Nm_per_rad2s2", m.drag.angular_Nm_per_rad2s2);
  o.line(1, "parts:");
  o.number(2, "motor_kg", m.parts.motor_kg);
  o.number(2, "propeller_kg", m.parts.propeller_kg);
  o.number(2, "esc_kg", m.parts.esc_kg);
  o.number(2, "arm_mounts_kg", m.parts.arm_mounts_kg);
  o.number(2, "tube_kg", m.parts.tube_kg);
  o.number(2, "connectors_kg", m.parts.connectors_kg);
  o.number(2, "battery_kg", m.parts.battery_kg);
  o.list(2, "battery_size_m", m.parts.battery_size_m);
  o.number(2, "electronics_kg", m.parts.electronics_kg);
  o.number(2, "wiring_kg", m.parts.wiring_kg);
  o.list(2, "plate_offset_m", m.parts.plate_offset_m);
  o.line(1, "latch:");
  o.number(2, "mass_kg", m.latch.mass_kg);
  o.word(2, "mode", latch_mode_word(m.latch.mode));
  o.line(1, "tube:");
  o.number(2, "outer_diameter_m", m.tube.outer_diameter_m);
  o.number(2, "inner_diameter_m", m.tube.inner_diameter_m);
  o.number(2, "youngs_modulus_Pa", m.tube.youngs_modulus_Pa);
}

}  // namespace

std::string resolved_yaml(const Scenario& s) {
  Out o;
  o.line(0, "# Resolved scenario of " + (s.source.empty() ? std::string("(built in code)") : one_line(s.source)) +
                ": every key with the value used, defaults filled in.");
  o.word(0, "format", kFormat);
  o.text(0, "name", s.name);
  o.text(0, "description", s.description);
  write_module(o, s.module);
  o.line(0, "assembly:");
  o.integer(1, "level", s.assembly.level);
  o.word(1, "representation", representation_word(s.assembly.representation));
  if (s.assembly.goal) {
    o.line(1, "goal:");
    o.list(2, "position_m", s.assembly.goal->position_m);
    o.number(2, "yaw_deg", s.assembly.goal->yaw_deg);
  }
  if (s.scatter) {  // its modules are drawn when the scenario is planned
    o.line(0, "scatter:");
    o.integer(1, "count", s.scatter->count);
    o.line(1, "box:");
    o.list(2, "min_m", s.scatter->min_m);
    o.list(2, "max_m", s.scatter->max_m);
    o.number(1, "min_separation_m", s.scatter->min_separation_m);
    o.word(1, "on_ground", s.scatter->on_ground ? "true" : "false");
    o.line(1, s.scatter->faulty.empty() ? "faulty: []" : "faulty:");
    for (const ScatterSpec::Faulty& g : s.scatter->faulty) {
      o.integer(2, "- count", g.count);
      write_known_faults(o, 3, g.faults);
    }
  }
  if (!s.scatter) o.line(0, s.initial.empty() ? "initial: []" : "initial:");
  for (const InitialBody& b : s.initial) {
    o.integer(1, "- level", b.level);
    if (b.free_slot)
      o.word(2, "first_module", "free");
    else
      o.integer(2, "first_module", b.first_module);
    o.list(2, "position_m", b.position_m);
    o.list(2, "rpy_deg", b.rpy_deg);
    o.list(2, "velocity_m_s", b.velocity_m_s);
    o.list(2, "angular_velocity_rad_s", b.angular_velocity_rad_s);
    o.word(2, "on_ground", b.on_ground ? "true" : "false");
    o.word(2, "guidance", guidance_word(b.guidance));
    o.word(2, "path", path_word(b.path));
    o.line(2, b.waypoints.empty() ? "waypoints: []" : "waypoints:");
    for (const Waypoint& w : b.waypoints) {
      o.number(3, "- t_s", w.t_s);
      o.list(4, "position_m", w.position_m);
      o.number(4, "yaw_deg", w.yaw_deg);
      o.list(4, "rpy_deg", w.rpy_deg);
      o.word(4, "land", w.land ? "true" : "false");
    }
    if (s.assembly.goal) write_known_faults(o, 2, b.faults);
  }
  if (!s.obstacles.empty()) {  // absent when none, so that files without obstacles read as before
    o.line(0, "obstacles:");
    for (const Obstacle& ob : s.obstacles) {
      o.word(1, "- shape", ob.shape == ObstacleShape::Box ? "box" : "cylinder");
      o.list(2, "centre_m", ob.centre_m);
      if (ob.shape == ObstacleShape::Box) {
        o.list(2, "size_m", ob.size_m);
        o.number(2, "yaw_deg", ob.yaw_deg);
      } else {
        o.number(2, "radius_m", ob.radius_m);
        o.number(2, "height_m", ob.height_m);
      }
    }
  }
  o.line(0, s.payloads.empty() ? "payloads: []" : "payloads:");
  for (const Payload& p : s.payloads) {
    o.text(1, "- name", p.name);
    o.number(2, "mass_kg", p.mass_kg);
    o.integer(2, "module", p.module);
    o.word(2, "vertex", fmt::format("p{}", p.vertex).c_str());
  }
  o.line(0, s.faults.empty() ? "faults: []" : "faults:");
  for (const FaultSpec& f : s.faults) {
    if (f.random_time) {
      o.number(1, "- from_s", f.from_s);
      o.number(2, "to_s", f.to_s);
    } else {
      o.number(1, "- t_s", f.t_s);
    }
    switch (f.pick) {
      case FaultPick::Rotors: o.line(2, fmt::format("rotors: [{}]", fmt::join(f.rotors, ", "))); break;
      case FaultPick::ModuleRotor:
        o.integer(2, "module", f.module);
        o.integer(2, "k", f.k);
        break;
      case FaultPick::Module: o.integer(2, "module", f.module); break;
      case FaultPick::Random: o.integer(2, "random", f.random); break;
    }
    o.word(2, "mode", fault_mode_word(f.mode));
    if (f.mode == FaultMode::Stuck) {
      if (f.speed_rad_s) o.number(2, "speed_rad_s", *f.speed_rad_s);
      else o.line(2, "# speed_rad_s: the speed the rotor had");
    }
    if (f.mode == FaultMode::Degraded) o.number(2, "factor", f.factor);
    o.word(2, "detection", fault_detection_word(f.detection));
    if (f.detection == FaultDetection::Delayed) o.number(2, "delay_s", f.delay_s);
  }
  // Absent when nominal, so that files without them read and digest as before.
  if (!s.uncertainty.modules.empty()) {
    o.line(0, "uncertainty:");
    o.line(1, "modules:");
    for (const ModuleUncertainty& m : s.uncertainty.modules) {
      o.list(2, "- thrust_factor", m.thrust_factor);
      o.list(3, "torque_factor", m.torque_factor);
      o.list(3, "motor_time_constant_factor", m.motor_time_constant_factor);
    }
  }
  if (s.wind != WindSpec{}) {
    o.line(0, "wind:");
    o.list(1, "velocity_m_s", s.wind.velocity_m_s);
  }
  write_controller(o, s.controller);
  write_docking(o, s.docking);
  if (s.assembly.goal) {  // the planner's settings: a self-assembly's only
    o.line(0, "planning:");
    o.word(1, "planner", s.planning.planner == Planner::RrtStar ? "rrtstar" : "rrtconnect");
    o.integer(1, "iterations", s.planning.iterations);
    o.number(1, "clearance_m", s.planning.clearance_m);
    o.number(1, "max_speed_m_s", s.planning.max_speed_m_s);
    o.number(1, "max_acceleration_m_s2", s.planning.max_acceleration_m_s2);
    if (s.planning.standoff_m)
      o.number(1, "standoff_m", *s.planning.standoff_m);
    else
      o.line(1, "# standoff_m: docking.standoff_m");
    o.number(1, "approach_speed_m_s", s.planning.approach_speed_m_s);
  }
  o.line(0, "sim:");
  o.number(1, "duration_s", s.sim.duration_s);
  o.number(1, "physics_rate_hz", s.sim.physics_rate_hz);
  o.number(1, "control_rate_hz", s.sim.control_rate_hz);
  o.number(1, "record_rate_hz", s.sim.record_rate_hz);
  o.integer(1, "seed", s.sim.seed);
  o.number(1, "landing_speed_m_s", s.sim.landing_speed_m_s);
  o.number(1, "landing_tilt_deg", s.sim.landing_tilt_deg);
  o.word(1, "stop_on_crash", s.sim.stop_on_crash ? "true" : "false");
  if (s.sim.rotor_commands.file.empty())
    o.line(1, "# rotor_commands: none (the controller flies)");
  else
    o.text(1, "rotor_commands", absolute_commands_path(s));
  o.line(0, "outputs:");
  o.text(1, "dir", s.outputs.dir);
  o.word(1, "latch_loads", s.outputs.latch_loads ? "true" : "false");
  return o.str();
}

}  // namespace ftasim::scenario
