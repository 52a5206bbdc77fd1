// The per-body steps of the flight loop: guidance, control with allocation, rotor and drag loads.
#include "engine/body_runtime.h"
#include "assembly/gravity.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/drag.h"

namespace ftasim::engine {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kGravity = assembly::kGravity_m_s2;

Eigen::Vector3d vec(const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }
}  // namespace

BodyState initial_state(const BodyModel& model, const scenario::InitialBody& init) {
  const Eigen::Matrix3d R_WB = rotation_from_rpy_deg(init.rpy_deg);
  BodyState s;
  s.q_WB = Eigen::Quaterniond(R_WB);
  s.com_W = vec(init.position_m) + R_WB * model.mass_G.com_m;
  s.velocity_W = vec(init.velocity_m_s);
  s.omega_W = R_WB * vec(init.angular_velocity_rad_s);
  return s;
}

std::vector<RotorTruth> rotor_truths(const scenario::Scenario& scenario, std::span<const assembly::Rotor> rotors) {
  const auto& modules = scenario.uncertainty.modules;
  if (modules.empty()) return {};
  std::vector<RotorTruth> out;
  out.reserve(rotors.size());
  for (const assembly::Rotor& r : rotors) {
    const auto m = static_cast<std::size_t>(r.id.value / 4), k = static_cast<std::size_t>(r.id.value % 4);
    if (m >= modules.size()) {
      out.emplace_back();
      continue;
    }
    const scenario::ModuleUncertainty& u = modules[m];
    out.push_back({u.thrust_factor[k], u.torque_factor[k], u.motor_time_constant_factor[k]});
  }
  return out;
}

BodyDesign make_body_design(const scenario::Scenario& scenario, const scenario::InitialBody& init, BodyModel model,
                            int world_index, RotorBank& rotors, double control_dt_s) {
  BodyDesign b;
  b.model = std::move(model);
  b.spec = &init;
  b.world_index = world_index;
  const auto& rs = scenario.module.rotor;
  b.rotor_begin = rotors.add_body(b.model.rotors, b.model.mass_G.com_m, rs, rotor_truths(scenario, b.model.rotors));
  b.rotor_end = rotors.size();
  assembly::Effectiveness effectiveness =
      assembly::effectiveness_matrix(b.model.rotors, b.model.mass_G.com_m, rs.k_thrust_N_per_rad2s2, rs.k_drag_Nm_per_rad2s2);
  if (scenario.controller.type == scenario::ControllerType::Lqr)
    b.lqr.emplace(design_body_lqr(scenario, b.model, effectiveness));
  else
    b.pid.emplace(scenario.controller.pid, b.model.mass_kg(), b.model.mass_G.inertia_kgm2, control_dt_s);
  b.allocator.emplace(std::move(effectiveness));
  if (init.path == scenario::Path::Spline && !init.waypoints.empty()) b.spline.emplace(flight_spline_of(init));
  return b;
}

assembly::FlightSpline flight_spline_of(const scenario::InitialBody& init) {
  std::vector<double> t;
  std::vector<Eigen::Vector4d> p;
  // From the start pose at t = 0 (level, its start yaw), unless the first waypoint is at 0.
  if (init.waypoints.empty() || init.waypoints.front().t_s > 0.0) {
    t.push_back(0.0);
    p.emplace_back(init.position_m[0], init.position_m[1], init.position_m[2], init.rpy_deg[2]);
  }
  for (const scenario::Waypoint& w : init.waypoints) {
    t.push_back(w.t_s);
    p.emplace_back(w.position_m[0], w.position_m[1], w.position_m[2], w.yaw_deg);
  }
  return assembly::FlightSpline(t, p);
}

BodyWork make_body_work(const BodyDesign& b) {
  const std::size_t n = b.rotor_count();
  BodyWork w;
  w.allocation = b.allocator->workspace();
  w.lower_F.resize(n);
  w.upper_F.resize(n);
  w.out_F.resize(n);
  w.known_factor.assign(n, 1.0);
  w.preferred_F.resize(n);
  return w;
}

LqrController design_body_lqr(const scenario::Scenario& scenario, const BodyModel& model) {
  const auto& rs = scenario.module.rotor;
  return design_body_lqr(scenario, model,
                         assembly::effectiveness_matrix(model.rotors, model.mass_G.com_m, rs.k_thrust_N_per_rad2s2,
                                                        rs.k_drag_Nm_per_rad2s2));
}

LqrController design_body_lqr(const scenario::Scenario& scenario, const BodyModel& model,
                              const assembly::Effectiveness& effectiveness) {
  const auto& rs = scenario.module.rotor;
  const std::vector<double> lower(model.rotors.size(), rs.speed_min_rad_s * rs.speed_min_rad_s);
  const std::vector<double> upper(model.rotors.size(), rs.speed_max_rad_s * rs.speed_max_rad_s);
  const Eigen::Vector3d authority = torque_authority_Nm(effectiveness, model.mass_kg() * kGravity, lower, upper);
  return LqrController(scenario.controller.lqr, model.mass_kg(), model.mass_G.inertia_kgm2, model.mass_G.com_m, authority);
}

Eigen::Vector3d body_position_W(const BodyDesign& b, const BodyState& s) {
  return s.com_W - s.q_WB * b.model.mass_G.com_m;
}

namespace {

// The body's start pose as a waypoint at t = 0: level, at its start yaw (what it holds before
// its first waypoint, and where a linear path's first segment starts).
scenario::Waypoint start_waypoint(const scenario::InitialBody& spec) {
  scenario::Waypoint w;
  w.t_s = 0.0;
  w.position_m = spec.position_m;
  w.yaw_deg = spec.rpy_deg[2];
  w.rpy_deg = {0.0, 0.0, spec.rpy_deg[2]};
  return w;
}

// The setpoint that holds waypoint w (zero reference velocity).
Setpoint hold_setpoint(const scenario::InitialBody& spec, const scenario::Waypoint& w) {
  Setpoint sp;
  sp.guidance = spec.guidance;
  sp.position_W = vec(w.position_m);
  sp.yaw_rad = w.yaw_deg / kRadToDeg;
  sp.attitude_WB = rotation_from_rpy_deg(w.rpy_deg);
  return sp;
}

}  // namespace

bool guide_body(const BodyDesign& b, BodyFlight& flight, double t_s) {
  const scenario::InitialBody& spec = *b.spec;
  const auto& wps = spec.waypoints;
  // The waypoint in force: the last one whose t_s has come (none before the first).
  std::size_t i = BodyFlight::kNoWaypoint;
  if (!wps.empty() && t_s >= wps.front().t_s) {
    i = flight.waypoint == BodyFlight::kNoWaypoint ? 0 : flight.waypoint;
    while (i + 1 < wps.size() && wps[i + 1].t_s <= t_s) ++i;
  }
  const bool changed = i != flight.waypoint || !flight.setpoint_set;
  const bool first = i == BodyFlight::kNoWaypoint;
  if (spec.path == scenario::Path::Spline) {
    // Along the spline: position, velocity and acceleration from the curve until its last knot,
    // then the last waypoint holds.
    if (!b.spline) {  // no waypoints: the start pose holds
      if (!changed) return false;
      flight.setpoint = hold_setpoint(spec, start_waypoint(spec));
      flight.waypoint = i;
      flight.setpoint_set = true;
      return false;
    }
    if (!changed && t_s >= b.spline->end_s()) return false;  // holding the last waypoint
    const assembly::FlightSpline::Sample x = b.spline->at(t_s);
    Setpoint& sp = flight.setpoint;
    sp.guidance = spec.guidance;
    sp.position_W = x.value.head<3>();
    sp.velocity_W = x.rate.head<3>();
    sp.acceleration_W = x.accel.head<3>();
    sp.yaw_rad = x.value[3] / kRadToDeg;
    sp.attitude_WB = rotation_from_rpy_deg({0.0, 0.0, x.value[3]});
    flight.waypoint = i;
    flight.setpoint_set = true;
    return changed && !first;
  }
  if (spec.path == scenario::Path::Steps) {
    if (!changed) return false;  // the setpoint holds
    flight.setpoint = hold_setpoint(spec, first ? start_waypoint(spec) : wps[i]);
    flight.waypoint = i;
    flight.setpoint_set = true;
    return !first;
  }
  // A linear path moves between the waypoint in force (the start pose before the first) and the
  // next; after the last there is none, and the last waypoint holds as with steps.
  const bool moving = first ? !wps.empty() : i + 1 < wps.size();
  if (!changed && !moving) return false;  // holding: nothing to recompute
  scenario::Waypoint start;
  if (first) start = start_waypoint(spec);
  const scenario::Waypoint& from = first ? start : wps[i];
  const scenario::Waypoint* to = moving ? &wps[first ? 0 : i + 1] : nullptr;
  if (changed) {
    flight.setpoint = hold_setpoint(spec, from);
    if (to) flight.setpoint.velocity_W = (vec(to->position_m) - vec(from.position_m)) / (to->t_s - from.t_s);
    flight.waypoint = i;
    flight.setpoint_set = true;
  }
  if (to) {
    // Only the interpolated pose changes along a segment; the attitude (a rotation from three
    // angles) only in attitude guidance, and only when the segment turns it.
    const double duration_s = to->t_s - from.t_s;
    const double u = std::clamp((t_s - from.t_s) / duration_s, 0.0, 1.0);
    double f = u;
    Setpoint& sp = flight.setpoint;
    if (spec.path == scenario::Path::Smooth) {  // minimum jerk: s(u) and its rate s'(u) / T
      f = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
      const double rate = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration_s;
      const double curvature = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration_s * duration_s);  // s''(u) / T^2
      const Eigen::Vector3d delta = vec(to->position_m) - vec(from.position_m);
      sp.velocity_W = delta * rate;
      sp.acceleration_W = delta * curvature;
    }
    for (int k = 0; k < 3; ++k) sp.position_W[k] = from.position_m[k] + (to->position_m[k] - from.position_m[k]) * f;
    sp.yaw_rad = (from.yaw_deg + (to->yaw_deg - from.yaw_deg) * f) / kRadToDeg;
    if (spec.guidance == scenario::Guidance::Attitude && from.rpy_deg != to->rpy_deg) {
      std::array<double, 3> rpy;
      for (int k = 0; k < 3; ++k) rpy[k] = from.rpy_deg[k] + (to->rpy_deg[k] - from.rpy_deg[k]) * f;
      sp.attitude_WB = rotation_from_rpy_deg(rpy);
    }
  }
  return changed && !first;
}

void control_body(const BodyDesign& b, BodyFlight& f, BodyWork& work, const BodyState& s, const RotorBank& bank,
                  RotorState& rotors) {
  ControlState cs;
  cs.R_WB = s.q_WB.toRotationMatrix();
  cs.position_W = body_position_W(b, s);
  cs.velocity_W = s.velocity_W;
  cs.omega_B = cs.R_WB.transpose() * s.omega_W;
  f.wrench_cmd = b.lqr ? b.lqr->update(cs, f.setpoint) : b.pid->update(f.pid, cs, f.setpoint);
  const std::size_t n = b.rotor_count();
  if (work.bounds_version != rotors.bounds_version) {  // the bounds change only with faults and crashes
    // What the controller knows: a healthy rotor, or one whose fault is not detected, has its
    // speed range; a known off one [0, 0], a known stuck one its speed, a known degraded one its
    // range with thrust factor f (F = f w^2, so that its column of the effectiveness stays).
    work.any_factor = false;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t r = b.rotor_begin + i;
      double lo = bank.min_speed_rad_s(r), hi = bank.max_speed_rad_s(r), factor = 1.0;
      switch (rotors.known[r]) {
        case kFaultOff: lo = hi = 0.0; break;
        case kFaultStuck: lo = hi = rotors.known_speed_rad_s[r]; break;
        case kFaultDegraded: factor = rotors.known_factor[r]; break;
        default: break;
      }
      if (rotors.stopped[r]) lo = hi = 0.0;
      work.lower_F[i] = factor * (lo * lo);
      work.upper_F[i] = factor * (hi * hi);
      work.known_factor[i] = factor;
      work.any_factor = work.any_factor || factor != 1.0;
    }
    work.bounds_version = rotors.bounds_version;
  }
  // The allocator's model is in w^2 and has no bearing friction: ask it for that much more.
  Eigen::Vector4d wrench = f.wrench_cmd;
  wrench.tail<3>() -= bank.friction_torque_B(rotors, b.rotor_begin, b.rotor_end);
  // Preferred: the squared speeds the rotors have now (the smallest change from where they are).
  std::span<const double> preferred = std::span<const double>(rotors.speed_sq_rad2_s2).subspan(b.rotor_begin, n);
  if (work.any_factor) {
    for (std::size_t i = 0; i < n; ++i) work.preferred_F[i] = work.known_factor[i] * preferred[i];
    preferred = work.preferred_F;
  }
  const assembly::AllocationResult result =
      b.allocator->allocate(wrench, work.lower_F, work.upper_F, preferred, work.out_F, work.allocation);
  f.saturated = result.saturated;
  for (std::size_t i = 0; i < n; ++i)
    rotors.set_command(b.rotor_begin + i, std::sqrt(std::max(work.out_F[i] / work.known_factor[i], 0.0)));
}

Wrench body_loads_B(const BodyDesign& b, const BodyState& s, const assembly::DragSpec& drag, RotorBank& bank,
                    RotorState& rotors, double dt_s) {
  const Eigen::Matrix3d R_BW = s.q_WB.conjugate().toRotationMatrix();
  const Eigen::Vector3d omega_B = R_BW * s.omega_W;
  const Eigen::Vector3d velocity_B = R_BW * s.velocity_W;
  const Wrench rotor = bank.advance(rotors, b.rotor_begin, b.rotor_end, dt_s, omega_B);
  const Wrench air = body_drag(b.model.module_centres_B, drag, velocity_B, omega_B);
  return Wrench{rotor.force_B + air.force_B, rotor.torque_B + air.torque_B};
}

double tilt_deg(const Eigen::Quaterniond& q_WB) {
  // R(2, 2) of the rotation: 1 - 2 (x^2 + y^2) of the unit quaternion.
  const double c = 1.0 - 2.0 * (q_WB.x() * q_WB.x() + q_WB.y() * q_WB.y());
  return std::acos(std::clamp(c, -1.0, 1.0)) * kRadToDeg;
}

}  // namespace ftasim::engine
