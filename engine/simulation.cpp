// Simulation: compiling the scenario's bodies and running the staged step.
#include "engine/simulation.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/core.h>

#include "engine/drag.h"

namespace ftasim::engine {

namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Eigen::Vector3d vec(const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

double tilt_deg(const Eigen::Matrix3d& R_WB) { return std::acos(std::clamp(R_WB(2, 2), -1.0, 1.0)) * kRadToDeg; }
}  // namespace

Simulation::Simulation(const scenario::Scenario& scenario)
    : scenario_(scenario),
      dt_s_(1.0 / scenario.sim.physics_rate_hz),
      control_every_(std::llround(scenario.sim.physics_rate_hz / scenario.sim.control_rate_hz)),
      record_every_(std::llround(scenario.sim.physics_rate_hz / scenario.sim.record_rate_hz)),
      total_steps_(std::llround(scenario.sim.duration_s * scenario.sim.physics_rate_hz)),
      world_(1.0 / scenario.sim.physics_rate_hz) {
  const double control_dt = dt_s_ * static_cast<double>(control_every_);
  for (const auto& init : scenario_.initial) {
    BodyRuntime b;
    b.model = compile_body(scenario_, init);
    b.spec = &init;
    const Eigen::Matrix3d R_WB = rotation_from_rpy_deg(init.rpy_deg);
    BodyState s;
    s.q_WB = Eigen::Quaterniond(R_WB);
    s.com_W = vec(init.position_m) + R_WB * b.model.mass_G.com_m;
    s.velocity_W = vec(init.velocity_m_s);
    s.omega_W = R_WB * vec(init.angular_velocity_rad_s);
    b.world_index = world_.add_body(b.model, s, scenario_.assembly.representation);
    b.rotor_begin = rotors_.add_body(b.model.rotors, b.model.mass_G.com_m, scenario_.module.rotor);
    b.rotor_end = rotors_.size();
    const std::size_t n = b.rotor_end - b.rotor_begin;
    b.lower_F.resize(n);
    b.upper_F.resize(n);
    b.preferred_F.resize(n);
    b.out_F.resize(n);
    const auto& rs = scenario_.module.rotor;
    assembly::Effectiveness effectiveness = assembly::effectiveness_matrix(
        b.model.rotors, b.model.mass_G.com_m, rs.k_thrust_N_per_rad2s2, rs.k_drag_Nm_per_rad2s2);
    if (scenario_.controller.type == scenario::ControllerType::Lqr) {
      for (std::size_t i = 0; i < n; ++i) {
        b.lower_F[i] = rs.speed_min_rad_s * rs.speed_min_rad_s;
        b.upper_F[i] = rs.speed_max_rad_s * rs.speed_max_rad_s;
      }
      const Eigen::Vector3d authority =
          torque_authority_Nm(effectiveness, b.model.mass_kg() * 9.80665, b.lower_F, b.upper_F);
      b.lqr.emplace(scenario_.controller.lqr, b.model.mass_kg(), b.model.mass_G.inertia_kgm2, b.model.mass_G.com_m, authority);
    } else {
      b.pid.emplace(scenario_.controller.pid, b.model.mass_kg(), b.model.mass_G.inertia_kgm2, control_dt);
    }
    b.allocator.emplace(std::move(effectiveness));
    module_count_ += static_cast<int>(b.model.modules.size());
    bodies_.push_back(std::move(b));
  }
  states_.resize(bodies_.size());
  events_.push_back(fmt::format(R"({{"type":"start","t":0,"bodies":{},"modules":{},"rotors":{}}})", bodies_.size(),
                                module_count_, rotors_.size()));
  // Start with the rotors at the speeds that hold the body's weight, as a flight starts from
  // hover: the first control step then only corrects, it does not spin up from rest.
  sense();
  guide();
  control();
  for (std::size_t i = 0; i < rotors_.size(); ++i) rotors_.speed_rad_s()[i] = rotors_.command_rad_s()[i];
}

Eigen::Vector3d Simulation::body_position_W(int b) const {
  const BodyState& s = states_[b];
  return s.com_W - s.q_WB * bodies_[b].model.mass_G.com_m;
}

void Simulation::step() {
  if (done_) return;
  // states_ hold the state at the start of this step: read at the end of the last one.
  if (steps_ % control_every_ == 0) {
    {
      StageTimer t(profile_, Stage::Guide);
      guide();
    }
    StageTimer t(profile_, Stage::Control);
    control();
  }
  {
    StageTimer t(profile_, Stage::Actuate);
    actuate();
  }
  {
    StageTimer t(profile_, Stage::Forces);
    apply_forces();
  }
  {
    StageTimer t(profile_, Stage::Integrate);
    integrate();
  }
  {
    StageTimer t(profile_, Stage::Sense);
    sense();
  }
  StageTimer t(profile_, Stage::Monitor);
  monitor();
}

void Simulation::sense() {
  for (std::size_t b = 0; b < bodies_.size(); ++b) states_[b] = world_.state(bodies_[b].world_index);
}

void Simulation::guide() {
  const double t = time_s();
  for (auto& b : bodies_) {
    const auto& wps = b.spec->waypoints;
    Setpoint sp;
    sp.guidance = b.spec->guidance;
    if (wps.empty() || t < wps.front().t_s) {
      sp.position_W = vec(b.spec->position_m);
      sp.yaw_rad = b.spec->rpy_deg[2] / kRadToDeg;
      sp.attitude_WB = rotation_from_rpy_deg({0.0, 0.0, b.spec->rpy_deg[2]});
    } else {
      std::size_t i = b.waypoint == BodyRuntime::kNoWaypoint ? 0 : b.waypoint;
      while (i + 1 < wps.size() && wps[i + 1].t_s <= t) ++i;
      if (i != b.waypoint)  // one event as each waypoint takes over, the first one included
        events_.push_back(fmt::format(R"({{"type":"waypoint","t":{},"body":{},"waypoint":{}}})", t,
                                      &b - bodies_.data(), i));
      b.waypoint = i;
      sp.position_W = vec(wps[i].position_m);
      sp.yaw_rad = wps[i].yaw_deg / kRadToDeg;
      sp.attitude_WB = rotation_from_rpy_deg(wps[i].rpy_deg);
    }
    b.setpoint = sp;
  }
}

void Simulation::control() {
  const auto& table = scenario_.sim.rotor_commands;
  if (!table.empty()) {
    // Open loop: the row in force at this time, held until the next row.
    const double t = time_s();
    const auto row_it = std::upper_bound(table.t_s.begin(), table.t_s.end(), t + 1e-12);
    if (row_it == table.t_s.begin()) return;  // before the first row: keep the start speeds
    const std::size_t row = static_cast<std::size_t>(row_it - table.t_s.begin()) - 1;
    auto command = rotors_.command_rad_s();
    for (std::size_t i = 0; i < rotors_.size(); ++i)
      command[i] = table.speed_rad_s[row * table.rotors + static_cast<std::size_t>(rotors_.rotor_id()[i])];
    return;
  }
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi) {
    BodyRuntime& b = bodies_[bi];
    const BodyState& s = states_[bi];
    ControlState cs;
    cs.R_WB = s.q_WB.toRotationMatrix();
    cs.position_W = body_position_W(static_cast<int>(bi));
    cs.velocity_W = s.velocity_W;
    cs.omega_B = cs.R_WB.transpose() * s.omega_W;
    b.wrench_cmd = b.lqr ? b.lqr->update(cs, b.setpoint) : b.pid->update(cs, b.setpoint);
    auto command = rotors_.command_rad_s();
    const auto speed = rotors_.speed_rad_s();
    if (b.bounds_version != rotors_.bounds_version()) {  // squared bounds change only with faults
      const auto lower = rotors_.lower_rad_s(), upper = rotors_.upper_rad_s();
      for (std::size_t i = 0; i < b.out_F.size(); ++i) {
        const std::size_t r = b.rotor_begin + i;
        b.lower_F[i] = lower[r] * lower[r];
        b.upper_F[i] = upper[r] * upper[r];
      }
      b.bounds_version = rotors_.bounds_version();
    }
    for (std::size_t i = 0; i < b.out_F.size(); ++i) {
      const double w = speed[b.rotor_begin + i];
      b.preferred_F[i] = w * w;  // the smallest change from where the rotors are
    }
    // The allocator's model is in w^2 and has no bearing friction: ask it for that much more.
    Eigen::Vector4d wrench = b.wrench_cmd;
    wrench.tail<3>() -= rotors_.friction_torque_B(b.rotor_begin, b.rotor_end);
    const assembly::AllocationResult result = b.allocator->allocate(wrench, b.lower_F, b.upper_F, b.preferred_F, b.out_F);
    b.saturated = result.saturated;
    for (std::size_t i = 0; i < b.out_F.size(); ++i) command[b.rotor_begin + i] = std::sqrt(std::max(b.out_F[i], 0.0));
  }
}

void Simulation::actuate() { rotors_.update_motors(dt_s_); }

void Simulation::apply_forces() {
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi) {
    const BodyRuntime& b = bodies_[bi];
    const BodyState& s = states_[bi];
    const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
    const Eigen::Vector3d omega_B = R_WB.transpose() * s.omega_W;
    const Eigen::Vector3d velocity_B = R_WB.transpose() * s.velocity_W;
    if (!world_.has_links(b.world_index)) {
      // All rotors of the body summed into one wrench: one Bullet call per body, not per rotor.
      const Wrench rotor = rotors_.body_wrench(b.rotor_begin, b.rotor_end, omega_B);
      const Wrench drag = body_drag(b.model.module_centres_B, scenario_.module.drag, velocity_B, omega_B);
      world_.apply(b.world_index, R_WB * (rotor.force_B + drag.force_B), R_WB * (rotor.torque_B + drag.torque_B));
      continue;
    }
    // Links: each module's own rotors and drag act on its own link, so that joint loads are real.
    for (std::size_t m = 0; m < b.model.modules.size(); ++m) {
      const std::size_t first = b.rotor_begin + 4 * m;
      const Wrench rotor = rotors_.body_wrench(first, first + 4, omega_B);
      const Wrench drag = body_drag(std::span(&b.model.module_centres_B[m], 1), scenario_.module.drag, velocity_B, omega_B);
      const Eigen::Vector3d force = rotor.force_B + drag.force_B;
      // body_wrench and body_drag give moments about the body's com; the link wants its own com.
      const Eigen::Vector3d torque = rotor.torque_B + drag.torque_B - b.model.module_mass_B[m].com_m.cross(force);
      world_.apply_to_module(b.world_index, static_cast<int>(m), R_WB * force, R_WB * torque);
    }
  }
}

void Simulation::integrate() {
  world_.step();
  ++steps_;
  if (steps_ >= total_steps_) stop("ok", -1, "the planned duration was reached");
}

void Simulation::stop(const std::string& status, int body, const std::string& why) {
  if (done_) return;
  status_ = status;
  done_ = true;
  // The last event of every run: why it ended (body -1 when no body caused it).
  events_.push_back(fmt::format(R"({{"type":"end","t":{},"status":"{}","body":{},"why":"{}"}})", time_s(), status,
                                body, why));
}

void Simulation::monitor() {
  for (std::size_t bi = 0; bi < bodies_.size() && status_ == "ok"; ++bi) {
    const BodyState& s = states_[bi];
    const int b = static_cast<int>(bi);
    if (!s.com_W.allFinite() || !s.velocity_W.allFinite() || s.com_W.norm() > 1e4) {
      stop("diverged", b, "the state left the finite range");
      return;
    }
    const double tilt = tilt_deg(s.q_WB.toRotationMatrix());
    max_tilt_deg_ = std::max(max_tilt_deg_, tilt);
    if (world_.touches_ground(bodies_[bi].world_index)) {
      stop("crashed", b, fmt::format("ground contact at {:.2f} m/s", s.velocity_W.norm()));
      return;
    }
    if (tilt > 90.0) {
      stop("lost_control", b, fmt::format("tilt {:.0f} deg", tilt));
      return;
    }
  }
}

double Simulation::position_error_m() const {
  double worst = 0.0;
  for (int b = 0; b < body_count(); ++b)
    worst = std::max(worst, (body_position_W(b) - bodies_[b].setpoint.position_W).norm());
  return worst;
}

void Simulation::module_poses(std::span<double> pose7, std::span<std::uint16_t> body_of_module) const {
  for (int bi = 0; bi < body_count(); ++bi) {
    const BodyRuntime& b = bodies_[bi];
    const BodyState& s = states_[bi];
    for (std::size_t m = 0; m < b.model.modules.size(); ++m) {
      const std::size_t id = static_cast<std::size_t>(b.model.modules[m].value);
      const Eigen::Vector3d p = s.com_W + s.q_WB * b.model.module_centres_B[m];
      double* out = &pose7[7 * id];
      out[0] = p.x();
      out[1] = p.y();
      out[2] = p.z();
      out[3] = s.q_WB.w();
      out[4] = s.q_WB.x();
      out[5] = s.q_WB.y();
      out[6] = s.q_WB.z();
      body_of_module[id] = static_cast<std::uint16_t>(bi);
    }
  }
}

std::vector<std::string> Simulation::take_events() {
  std::vector<std::string> out;
  out.swap(events_);
  return out;
}

}  // namespace ftasim::engine
