// Simulation: compiling the scenario's bodies and running the staged step.
#include "engine/simulation.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "engine/drag.h"

namespace ftasim::engine {

Simulation::Simulation(const scenario::Scenario& scenario)
    : scenario_(scenario),
      dt_s_(1.0 / scenario.sim.physics_rate_hz),
      control_every_(std::llround(scenario.sim.physics_rate_hz / scenario.sim.control_rate_hz)),
      record_every_(std::llround(scenario.sim.physics_rate_hz / scenario.sim.record_rate_hz)),
      total_steps_(std::llround(scenario.sim.duration_s * scenario.sim.physics_rate_hz)),
      world_(1.0 / scenario.sim.physics_rate_hz) {
  const double control_dt = dt_s_ * static_cast<double>(control_every_);
  for (const auto& init : scenario_.initial) {
    BodyModel model = compile_body(scenario_, init);
    const int world_index = world_.add_body(model, initial_state(model, init), scenario_.assembly.representation);
    bodies_.push_back(make_body_runtime(scenario_, init, std::move(model), world_index, rotors_, control_dt));
    module_count_ += static_cast<int>(bodies_.back().model.modules.size());
  }
  states_.resize(bodies_.size());
  events_.push_back(fmt::format(R"({{"type":"start","t":0,"bodies":{},"modules":{},"rotors":{}}})", bodies_.size(),
                                module_count_, rotors_.size()));
  // Start with the rotors at the speeds that hold the body's weight, as a flight starts from
  // hover: the first control step then only corrects, it does not spin up from rest.
  sense();
  guide();
  control();
  rotors_.hold_commands();
}

Eigen::Vector3d Simulation::body_position_W(int b) const { return engine::body_position_W(bodies_[b], states_[b]); }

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
    StageTimer t(profile_, Stage::Rotors);
    apply_loads();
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
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi)
    if (guide_body(bodies_[bi], t))  // one event as each waypoint takes over, the first one included
      events_.push_back(fmt::format(R"({{"type":"waypoint","t":{},"body":{},"waypoint":{}}})", t, bi,
                                    bodies_[bi].waypoint));
}

void Simulation::control() {
  const auto& table = scenario_.sim.rotor_commands;
  if (!table.empty()) {
    // Open loop: the row in force at this time, held until the next row.
    const double t = time_s();
    const auto row_it = std::upper_bound(table.t_s.begin(), table.t_s.end(), t + 1e-12);
    if (row_it == table.t_s.begin()) return;  // before the first row: keep the start speeds
    const std::size_t row = static_cast<std::size_t>(row_it - table.t_s.begin()) - 1;
    for (std::size_t i = 0; i < rotors_.size(); ++i)
      rotors_.set_command(i, table.speed_rad_s[row * table.rotors + static_cast<std::size_t>(rotors_.rotor_id()[i])]);
    return;
  }
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi) control_body(bodies_[bi], states_[bi], rotors_);
}

void Simulation::apply_loads() {
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi) {
    const BodyRuntime& b = bodies_[bi];
    const BodyState& s = states_[bi];
    if (!world_.has_links(b.world_index)) {
      // All rotors of the body summed into one wrench: one Bullet call per body, not per rotor.
      const Wrench w = body_loads_B(b, s, scenario_.module.drag, rotors_, dt_s_);
      world_.apply(b.world_index, s.q_WB * w.force_B, s.q_WB * w.torque_B);
      continue;
    }
    // Links: each module's own rotors and drag act on its own link, so that joint loads are real.
    const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
    const Eigen::Vector3d omega_B = R_WB.transpose() * s.omega_W;
    const Eigen::Vector3d velocity_B = R_WB.transpose() * s.velocity_W;
    for (std::size_t m = 0; m < b.model.modules.size(); ++m) {
      const std::size_t first = b.rotor_begin + 4 * m;
      const Wrench rotor = rotors_.advance(first, first + 4, dt_s_, omega_B);
      const Wrench drag = body_drag(std::span(&b.model.module_centres_B[m], 1), scenario_.module.drag, velocity_B, omega_B);
      const Eigen::Vector3d force = rotor.force_B + drag.force_B;
      // advance and body_drag give moments about the body's com; the link wants its own com.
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
    const double tilt = tilt_deg(s.q_WB);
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
  for (int b = 0; b < body_count(); ++b) {
    const Eigen::Vector3d error = body_position_W(b) - bodies_[b].setpoint.position_W;
    // Attitude guidance holds the altitude only: x and y drift by design.
    const bool altitude_only = bodies_[b].setpoint.guidance == scenario::Guidance::Attitude;
    worst = std::max(worst, altitude_only ? std::abs(error.z()) : error.norm());
  }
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
