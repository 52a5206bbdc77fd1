// LatchLoads: what every latch of every flying rigid assembly carries over a record step, from the truss model (outputs.latch_loads).
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "assembly/body_truss.h"
#include "engine/latch_load_totals.h"
#include "engine/simulation.h"

namespace ftasim::engine {

// One row of latch_loads.csv: the force module_b's side of port `port` (its index in the target
// assembly's assembly_ports) transmits to module_a's at their shared joint, world frame, and the
// largest |axial force| over the members of the two modules.
struct LatchLoadRow {
  BodyId body;
  int port = 0;
  int module_a = 0, module_b = 0;  // module ids
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();
  double axial_max_N = 0.0;
};

// The loads are solved for a body that holds a whole group of the fractal (level 1 or more: as a
// pin-jointed truss anything less is a mechanism), flies (neither resting nor crashed), touches
// nothing (ground, obstacle, or another body within Bullet's contact threshold: their forces
// are not measured) and was in no capture as the step began (the pull acted on it). Its loads over the step just taken (docs/structure.md): gravity; the
// inertial loads of its rigid motion, measured from Bullet's states at the step's start and end
// (the base's velocity change over dt, the angular velocity as the step began, as Bullet's
// explicit step uses them); each rotor's thrust and couple at the speeds the step flew; each
// module's drag. The truss of each body is set up and factored when the body is first solved,
// and kept while it flies.
class LatchLoads {
 public:
  explicit LatchLoads(const scenario::Scenario& scenario);
  // Continuing a run saved at step `at_step` with `totals` so far (Simulation::restored_*): the
  // record at that step, which the saved run made and counted, is not counted again.
  void resume(const LatchLoadTotals& totals, std::int64_t at_step);
  ~LatchLoads();

  // The loads over the step just taken (call after it, on a record step): rows() and
  // member_forces_N() then hold them. Without the step's starting states (the run's first
  // record) there are none.
  void compute(const Simulation& sim);
  const std::vector<LatchLoadRow>& rows() const { return rows_; }
  // Per module (id order) its 24 members' axial forces [N], tension positive (member 6 s + e:
  // submodule s, edge e), NaN where none was solved at this record.
  const std::vector<float>& member_forces_N() const { return member_forces_N_; }

  // Over every record so far: the largest latch force, member force and residual (the largest
  // support reaction: how far the measured motion and the modelled loads disagree), and how
  // many body solves there were.
  double max_latch_force_N() const { return totals_.max_latch_N; }
  double max_member_force_N() const { return totals_.max_member_N; }
  double max_residual_N() const { return totals_.max_residual_N; }
  std::int64_t solves() const { return totals_.solves; }
  const LatchLoadTotals& totals() const { return totals_; }

 private:
  struct Body;  // a body's truss and its scratch
  Body* body_for(const Simulation& sim, int b);

  const scenario::Scenario& scenario_;
  std::map<std::uint64_t, std::unique_ptr<Body>> bodies_;  // by body id; dropped when the body is gone
  std::vector<LatchLoadRow> rows_;
  std::vector<float> member_forces_N_;
  LatchLoadTotals totals_;
  std::int64_t recounted_step_ = -1;  // resume: the step whose record the saved run counted
};

}  // namespace ftasim::engine
