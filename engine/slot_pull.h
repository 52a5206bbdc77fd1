// SlotPullLaw and SlotPullDef: the soft pull of a capture as plain values, made by the docking law and applied by the Bullet adapter.
#pragma once

#include <Eigen/Core>

#include "engine/stable_id.h"

namespace ftasim::engine {

// A pull's handle in the Bullet world: handed out in order, never reused (a removed pull's id
// stays removed: PhysicsWorld::has_pull is false for it, and using it otherwise is refused).
using PullId = StableId<struct PullTag>;
inline constexpr PullId kNoPull{};

// Apart from the constraint that enforces them (engine/bullet/slot_pull_constraint.h, which
// includes Bullet) so that docking (slot_pull_def) can build a pull without seeing Bullet.

// The pull's law and bounds (DockingSpec's pull_* keys, which hold the defaults).
struct SlotPullLaw {
  double force_N = 0;          // |F| on the arriving body never exceeds this
  double torque_Nm = 0;        // |T| likewise
  double frequency_rad_s = 0;  // natural frequency of the relative motion
  double damping_ratio = 0;
};

// The soft pull of a capture as a Bullet constraint (PhysicsWorld::add_pull): it draws the
// arriving body's com onto the point of the receiving body where that com belongs in the slot,
// and turns the arriving body's frame B onto the receiving body's (every module of the assembly
// has the same attitude), the relative motion following a spring-damper of natural frequency
// law.frequency_rad_s and damping ratio law.damping_ratio, |force| <= law.force_N and |torque|
// <= law.torque_Nm. The force acts at the arriving com on both bodies, opposite, the torques
// opposite: the pair's linear and angular momentum are kept.
struct SlotPullDef {
  Eigen::Vector3d slot_com_B = Eigen::Vector3d::Zero();  // the arriving com's slot point: receiving frame B, from its com
  SlotPullLaw law;
};

}  // namespace ftasim::engine
