// Simulation: a compiled scenario stepping in Bullet under closed-loop (or open-loop) rotor control.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "assembly/allocation.h"
#include "engine/body_model.h"
#include "engine/body_runtime.h"
#include "engine/physics_world.h"
#include "engine/lqr_controller.h"
#include "engine/pid_controller.h"
#include "engine/rotor_bank.h"
#include "engine/scenario.h"
#include "engine/stage_profile.h"

namespace ftasim::engine {

class Simulation {
 public:
  explicit Simulation(const scenario::Scenario& scenario);

  void step();
  bool finished() const { return done_; }
  double time_s() const { return static_cast<double>(steps_) * dt_s_; }
  std::int64_t steps() const { return steps_; }
  double dt_s() const { return dt_s_; }

  int body_count() const { return static_cast<int>(bodies_.size()); }
  const BodyRuntime& body(int b) const { return bodies_[b]; }
  BodyState body_state(int b) const { return world_.state(bodies_[b].world_index); }
  // The body's geometric centre (what positions in scenario files and waypoints refer to).
  Eigen::Vector3d body_position_W(int b) const;
  const RotorBank& rotors() const { return rotors_; }
  PhysicsWorld& world() { return world_; }
  const scenario::Scenario& scenario() const { return scenario_; }
  int module_count() const { return module_count_; }
  bool record_due() const { return steps_ % record_every_ == 0; }

  // Every module's world pose (centroid x y z, quaternion w x y z), module order; body of each.
  void module_poses(std::span<double> pose7, std::span<std::uint16_t> body_of_module) const;

  // "ok" or why the run stopped early: "crashed", "diverged", "lost_control".
  const std::string& status() const { return status_; }
  double max_tilt_deg() const { return max_tilt_deg_; }
  // Distance of each body's geometric centre from its setpoint (the altitude difference only in
  // attitude guidance, which does not hold x and y), largest over bodies.
  double position_error_m() const;
  // Events since the last call, one JSON object each (time order).
  std::vector<std::string> take_events();
  const StageProfile& profile() const { return profile_; }

 private:
  void sense();
  void guide();
  void control();
  void apply_loads();  // motor lag, rotor and drag loads into Bullet
  void integrate();
  void monitor();
  void stop(const std::string& status, int body, const std::string& why);

  scenario::Scenario scenario_;
  double dt_s_;
  std::int64_t control_every_, record_every_, total_steps_;
  std::int64_t steps_ = 0;
  PhysicsWorld world_;
  RotorBank rotors_;
  std::vector<BodyRuntime> bodies_;
  std::vector<BodyState> states_;
  int module_count_ = 0;
  bool done_ = false;
  std::string status_ = "ok";
  double max_tilt_deg_ = 0.0;
  std::vector<std::string> events_;
  StageProfile profile_;
};

}  // namespace ftasim::engine
