// Docking: which bodies may latch, how far the arriving one is from its slot, the latch states, the pull of a capture.
#pragma once

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "assembly/docking_pair.h"
#include "assembly/fractal.h"
#include "engine/body_model.h"
#include "engine/body_state.h"
#include "engine/scenario.h"
#include "engine/slot_pull.h"
#include "engine/state_hash.h"

namespace ftasim::engine {

// The docking rule on module sets is assembly's (assembly/docking_pair.h); the engine applies it
// to its bodies.
using assembly::DockingPair;

// Whether bodies a and b may dock, and how: assembly::docking_pair on their groups and modules,
// with their module circumradius.
std::optional<DockingPair> docking_pair(const BodyModel& a, const BodyModel& b, int target_level);

// How far the arriving body is from its slot pose. Every quantity is relative: the receiving
// body may move and turn.
struct DockingMeasure {
  Eigen::Vector3d error_R = Eigen::Vector3d::Zero();  // arriving G minus its slot point, receiving frame
  double axial_gap_m = 0;        // error along the slot axis; > 0 while farther out than the slot
  double lateral_m = 0;          // norm of the error across the axis
  double attitude_deg = 0;       // angle of the arriving body's attitude relative to its slot attitude
  double closing_speed_m_s = 0;  // rate at which the axial gap shrinks (> 0 approaching)
  // Norm of the arriving G's velocity relative to the receiving body's velocity field at that point.
  double relative_speed_m_s = 0;
  double relative_rate_deg_s = 0;  // norm of the difference of the angular velocities
};

// a, b and their states in the order given to docking_pair. A body's G is at
// com_W - q_WB * model.mass_G.com_m.
DockingMeasure measure(const DockingPair& pair, const BodyModel& a, const BodyState& state_a, const BodyModel& b,
                       const BodyState& state_b);

// The envelopes of DockingSpec (scenario.h) on one measure: the capture envelope (all five at
// once; the gap and the closing speed either way), and the latch gate (|axial gap| and the
// lateral misalignment each within latch_gap_m, attitude and relative speed within theirs).
bool in_capture_envelope(const DockingMeasure& m, const scenario::DockingSpec& spec);
bool in_latch_gate(const DockingMeasure& m, const scenario::DockingSpec& spec);

enum class LatchState { Free, Captured, Latched };

enum class LatchEvent {
  None,
  Captured,   // the soft pull starts; the pair stops colliding
  Latched,    // the latch gate held for latch_hold_s: the bodies merge
  Released,   // a capture that did not close; `reason` says why; the body backs off
  BackedOff,  // after a release, the body reached its stand-off: it may try again
};

struct LatchStep {
  LatchEvent event = LatchEvent::None;
  std::string_view reason;  // "timeout" or "gap_opened" for Released, else empty
};

// One latch pair: free -> captured -> latched, and captured -> free on a failed capture (then
// backing off until the axial gap reaches standoff_m, and free to capture again). Latched is
// final. Times compare within 1e-9 s, so that a hold of 0.1 s at a 1 kHz step latches on the
// 100th step inside the gate however the step times were summed.
class LatchPair {
 public:
  // One step at time t_s: what happened.
  LatchStep update(const DockingMeasure& m, double t_s, const scenario::DockingSpec& spec);

  LatchState state() const { return state_; }
  // After a release, until the body has backed off to its stand-off (axial gap >= standoff_m).
  bool backing_off() const { return backing_off_; }
  std::optional<double> capture_time_s() const { return capture_time_s_; }  // of the current or last capture
  std::optional<double> hold_start_s() const { return hold_start_s_; }      // of the current hold in the latch gate
  std::optional<double> latch_time_s() const { return latch_time_s_; }
  int captures() const { return captures_; }
  int failed_captures() const { return failed_captures_; }
  std::string_view last_release_reason() const { return last_release_reason_; }
  template <class V>
  void visit_state(V& v) {
    v(state_);
    v(backing_off_);
    v(capture_time_s_);
    v(hold_start_s_);
    v(latch_time_s_);
    v(captures_);
    v(failed_captures_);
    // The reason as its index among the two (0: none), so that a reader gets Bullet-free static text back.
    int reason = last_release_reason_.empty() ? 0 : last_release_reason_ == "gap_opened" ? 1 : 2;
    v(reason);
    if constexpr (V::kReads) {
      if (reason < 0 || reason > 2) throw StateFileError("damaged: a latch's release reason is unknown");
      last_release_reason_ = reason == 0 ? "" : reason == 1 ? "gap_opened" : "timeout";
    }
  }

 private:
  LatchStep release(std::string_view reason);

  LatchState state_ = LatchState::Free;
  bool backing_off_ = false;
  std::optional<double> capture_time_s_, hold_start_s_, latch_time_s_;
  int captures_ = 0;
  int failed_captures_ = 0;
  std::string_view last_release_reason_;
};

// The soft six-degree-of-freedom pull of a capture, for each body at its com (world frame;
// index 0: the first body given to docking_pair). A spring-damper on the arriving body's pose
// error relative to its slot: F = -mu (w^2 e + 2 z w v), T = -J (w^2 theta + 2 z w omega), with
// mu and J the pair's reduced mass and inertia (world axes), w = pull_frequency_rad_s,
// z = pull_damping_ratio, e and v the position error and the relative velocity of the arriving
// G, theta the rotation vector from the slot attitude to the arriving body's and omega the
// difference of the angular velocities; |F| and |T| are clamped to pull_force_N and
// pull_torque_Nm. The receiving body gets -F at its com, and -T plus the moment of the pair
// (c_arriving - c_receiving) x (-F), so that the force acts along one line through the arriving
// body's com and the pair conserves linear and angular momentum.
struct CouplingWrench {
  std::array<Eigen::Vector3d, 2> force_W = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> torque_W = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

CouplingWrench coupling_wrench(const DockingPair& pair, const BodyModel& a, const BodyState& state_a,
                               const BodyModel& b, const BodyState& state_b, const scenario::DockingSpec& spec);

// The same pull as a Bullet constraint (docking.pull: constraint; PhysicsWorld::add_pull from the
// arriving body to the receiving one): the spec's law and bounds, and the arriving body's com
// in its slot, slot_offset_m plus the arriving com's offset from its G, from the receiving com
// in the receiving frame. a and b in the order given to docking_pair.
SlotPullDef slot_pull_def(const DockingPair& pair, const BodyModel& a, const BodyModel& b,
                          const scenario::DockingSpec& spec);

}  // namespace ftasim::engine
