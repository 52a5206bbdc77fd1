// Simulation: a compiled scenario stepping in Bullet under closed-loop (or open-loop) rotor control.
#pragma once

#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "assembly/allocation.h"
#include "engine/body_model.h"
#include "engine/body_runtime.h"
#include "engine/model.h"
#include "engine/docking.h"
#include "engine/bullet/physics_world.h"
#include "engine/events.h"
#include "engine/latch_load_totals.h"
#include "engine/lqr_controller.h"
#include "engine/pid_controller.h"
#include "engine/rotor_bank.h"
#include "engine/run_status.h"
#include "engine/scenario.h"
#include "engine/state.h"
#include "engine/stage_profile.h"
#include "engine/state_file.h"
#include "engine/step_executor.h"

namespace ftasim::engine {

class Simulation {
 public:
  // threads: how many the stages' parallel loops use (StepExecutor); outputs are the same for any.
  explicit Simulation(const scenario::Scenario& scenario, int threads = 1);
  // The run continued from a saved state (save_state) of this scenario: exactly where the saved
  // run was after its step, without re-simulating; the steps that follow are those the saved run
  // took (byte-identical outputs). `sections` are this scenario's digests
  // (tools/scenario/scenario_digest.h), which must match those saved. The scenario's
  // sim.duration_s may differ (beyond the state's time) and sim.seed may. StateFileError (one
  // line) for a file that is not a state, truncated, damaged, of another format version, or of
  // a scenario that differs.
  Simulation(const scenario::Scenario& scenario, std::string_view saved_state, const ScenarioSections& sections,
             int threads = 1);
  // The whole state after the last step, as a state file's bytes (engine/state_file.h), with
  // what the outputs carry across (not part of the state's hash): each body's state as the
  // step began (for the latch loads of the record there) and `latch_totals` (the recorder's).
  std::string save_state(const ScenarioSections& sections, const LatchLoadTotals& latch_totals = {}) const;
  int threads() const { return executor_.threads(); }

  void step();
  bool finished() const { return state_.done; }
  double time_s() const { return static_cast<double>(state_.steps) * model_.dt_s; }
  std::int64_t steps() const { return state_.steps; }
  double dt_s() const { return model_.dt_s; }

  // What does not change between two merges, and what does (engine/model.h, engine/state.h).
  const Model& model() const { return model_; }
  const State& state() const { return state_; }

  int body_count() const { return static_cast<int>(model_.bodies.size()); }
  // Body b (an index among the bodies flying now): its stable id, design and flight state.
  BodyId body_id(int b) const { return model_.bodies[static_cast<std::size_t>(b)].id; }
  const BodyDesign& body(int b) const { return model_.bodies[static_cast<std::size_t>(b)]; }
  const BodyFlight& flight(int b) const { return state_.bodies[static_cast<std::size_t>(b)]; }
  // The index of the flying body with this id. An id of no body flying now (merged into another,
  // or never made) is a broken invariant: ids are never reused, so an id kept across a merge is
  // refused rather than finding whichever body took its place.
  int index_of(BodyId id) const;
  const BodyDesign& body(BodyId id) const { return body(index_of(id)); }
  BodyState body_state(BodyId id) const { return body_state(index_of(id)); }
  BodyState body_state(int b) const { return world_->state(model_.bodies[static_cast<std::size_t>(b)].world_index); }
  // The body's geometric centre (what positions in scenario files and waypoints refer to).
  Eigen::Vector3d body_position_W(int b) const;
  const RotorBank& rotors() const { return model_.rotors; }
  const RotorState& rotor_state() const { return state_.rotors; }
  PhysicsWorld& world() { return *world_; }
  const PhysicsWorld& world() const { return *world_; }
  // outputs.latch_loads: the body as the step just taken began (its pose and velocities, and
  // whether a capture pulled it during the step), kept by sense after every step; nullptr
  // before the first step and for a body that a merge made in this step.
  struct StepStart {
    BodyState motion;
    bool pulled = false;
  };
  const StepStart* step_start(int b) const;  // b: the body's index now
  // A run continued from a saved state: the step it continued from and the latch loads' totals
  // the saved run had reached (saved with save_state's `latch_totals`); -1 and zeros otherwise.
  std::int64_t restored_at_step() const { return restored_at_step_; }
  const LatchLoadTotals& restored_latch_totals() const { return restored_latch_totals_; }
  const scenario::Scenario& scenario() const { return scenario_; }
  int module_count() const { return model_.module_count; }
  bool record_due() const { return state_.steps % model_.record_every == 0; }

  // Every module's world pose (centroid x y z, quaternion w x y z), module order; the id of the
  // body each belongs to.
  void module_poses(std::span<double> pose7, std::span<std::uint16_t> body_of_module) const;

  // Ok, or why the run stopped early.
  RunStatus status() const { return state_.status; }
  double max_tilt_deg() const { return state_.max_tilt_deg; }
  double max_yaw_rate_deg_s() const { return state_.max_yaw_rate_deg_s; }
  // Distance of each body's geometric centre from its setpoint (the altitude difference only in
  // attitude guidance, which does not hold x and y), largest over the bodies that did not crash.
  double position_error_m() const;
  // Events since the last call, in time order (the recorder serialises them: event_json).
  std::vector<Event> take_events();

  // Bodies that crashed so far, and bodies resting on the ground now.
  int bodies_crashed() const { return state_.bodies_crashed; }
  int bodies_landed() const;

  // Docking so far: merges done, captures released without a latch.
  int merges() const { return state_.merges; }
  int captures_failed() const { return state_.captures_failed; }
  // Contacts between bodies not meant to dock, and with obstacles (events `collision`).
  int collisions() const { return state_.collisions; }
  // Approaches flown again after a back-off (events `backed_off`).
  int retries() const { return state_.retries; }
  // When the merge that completed the target assembly came; nullopt while it has not.
  std::optional<double> assembled_at_s() const {
    return state_.assembled_s < 0.0 ? std::nullopt : std::optional<double>(state_.assembled_s);
  }
  // Wall time of each merge so far, s (for profiles and benchmarks; never written to outputs).
  const std::vector<double>& merge_wall_s() const { return merge_wall_s_; }
  // Whether one body holds every module of the target assembly (each then exactly in its slot).
  bool assembled() const;
  // Slot errors of every module against the target assembly placed on the body that holds
  // module 0: the number within 1 cm and 1 deg of its slot, and the largest errors.
  struct SlotErrors {
    int modules_in_slot = 0;
    double max_error_m = 0;
    double max_attitude_error_deg = 0;
  };
  SlotErrors slot_errors() const;
  const StageProfile& profile() const { return profile_; }

  // StateHash (engine/state_hash.h) of the state's field list (visit_state in engine/state.h,
  // then Bullet's side, engine/world_state.h): equal hashes at equal times are what the
  // thread-count and restore identity tests compare.
  std::uint64_t state_hash() const;
  // Every merge so far, in order: which two bodies made which.
  const std::vector<MergeRecord>& merge_log() const { return model_.merge_log; }

 private:
  void sense();
  void guide();
  void control();
  void apply_loads();  // motor lag, rotor and drag loads into Bullet, and the captures' pull (wrench or constraint)
  void dock();         // the latch pairs: capture, release, back-off, latch and merge
  void merge(std::size_t pair_index);
  void find_docking_candidates();
  std::array<BodyId, 2> pair_ids(int receiving, int arriving) const;
  void integrate();
  // After the bodies or the bank changed (start, merge, restore): the work slots and the rotor
  // blocks and energy slots.
  void plan_parallel_work();
  // The field list (engine/state.h) and Bullet's side: what state_hash() hashes and save_state()
  // writes, and what a restore reads back into the bodies rebuilt from the structure (restore).
  template <class V>
  void visit_state(V& v);
  void restore(std::string_view body);
  void check_restored() const;
  // The constants from the scenario, no body yet: then start() (a new flight) or restore().
  struct Unstarted {};
  Simulation(const scenario::Scenario& scenario, int threads, Unstarted);
  void start();
  // Rotor faults at the start of a step: the scenario's entries whose time has come are armed
  // (their draws made), armed faults strike, struck ones are detected (events fault and
  // fault_detected).
  void inject_faults();
  void arm_fault(const scenario::FaultSpec& spec);
  void monitor();
  void stop(RunStatus status, int body, std::string why);
  // The body hit the ground too hard: it lies there with its rotors stopped, its docking pairs
  // dropped; the run ends if sim.stop_on_crash or no body flies any more.
  // `what` ended its flight, for the run's end reason ("ground contact", "obstacle contact").
  void crash(int body, double speed_m_s, double tilt_deg, const char* what);
  // New contacts between bodies not docking with each other (PhysicsWorld::touching_pairs): collisions.
  void note_collisions();
  // Resting with nowhere higher to go: the rotors idle and the controller waits.
  bool idles(const BodyDesign& d, const BodyFlight& f) const;

  scenario::Scenario scenario_;
  Model model_;
  State state_;
  std::unique_ptr<PhysicsWorld> world_;  // a new one when a saved state is restored
  std::vector<BodyWork> work_;           // per body: its control scratch (neither model nor state)
  std::vector<Event> events_;
  StageProfile profile_;
  std::vector<double> merge_wall_s_;
  WorldState restored_world_;  // restore: the world's state as read, until the world is rebuilt
  // The scenario's faults in the order they are armed (by arm time, then as written), and how
  // many of them are armed: derived from the steps taken (those armed by the last step's
  // start), so not state; a continued run may have other faults after its state's time.
  std::vector<std::size_t> fault_order_;
  std::size_t faults_armed_ = 0;

  // The parallel stages' layout (plan_parallel_work) and per-step slots, sized at the start and at
  // merges: each task writes only its own slots, and reductions read them in a fixed order.
  StepExecutor executor_;
  // A collapsed body with more than kRotorBlock rotors is advanced in blocks of that many, which
  // may run on different threads; the block sums are added in block order. A body with fewer is
  // one block, as one loop over its rotors.
  static constexpr std::size_t kRotorBlock = 1024;
  // Sense, guide, monitor and the docking watch take well under a microsecond per body or pair:
  // split only in tasks of this many, so that a task outweighs waking a worker (measured:
  // below that a sleeping worker rarely joins before the master is done; docs/performance.md).
  static constexpr std::size_t kLightGrain = 2048;
  struct RotorBlock {
    std::size_t body, begin, end;
  };
  std::vector<RotorBlock> rotor_blocks_;     // of the bodies with more than one block, in order
  std::vector<std::size_t> first_block_;     // per body: its first entry in rotor_blocks_ (or none)
  std::vector<std::uint8_t> links_;          // per body: the links representation
  std::vector<RotorSums> block_sums_;
  std::vector<std::size_t> energy_slot_;     // per body: its first slot in energy_J_ (links: one per module)
  std::vector<double> energy_J_;             // the step's shaft energy of each advance, summed in order
  std::vector<Eigen::Vector3d> load_force_W_, load_torque_W_;  // the same slots' loads, applied in order
  std::vector<std::uint8_t> took_over_;      // guide: a waypoint took over this call
  std::vector<double> tilt_deg_;             // monitor: each body's tilt after the step
  std::vector<std::uint8_t> near_slot_;      // dock: a free pair within the capture reach
  // sense: the bodies that struck an obstacle in this step, crashed by monitor.
  struct Struck {
    int body;
    double speed_m_s, tilt_deg;
  };
  std::vector<Struck> struck_;
  std::vector<std::uint64_t> contacts_;  // note_collisions: the pairs in contact after this step
  Eigen::Vector3d wind_W_ = Eigen::Vector3d::Zero();  // the scenario's steady wind: drag acts on the air speed
  // outputs.latch_loads: each body as step before_step_ began, and its id (sense keeps them after
  // every step; not State: a saved state carries them beside it).
  std::vector<StepStart> step_start_;
  std::vector<BodyId> before_id_;
  std::int64_t before_step_ = -1;
  std::int64_t restored_at_step_ = -1;
  LatchLoadTotals restored_latch_totals_;
};

}  // namespace ftasim::engine
