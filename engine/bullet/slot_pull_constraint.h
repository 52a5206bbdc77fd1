// SlotPullConstraint: the soft, bounded six-row Bullet constraint that draws a captured body into its slot.
#pragma once

#include <array>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

#include "engine/slot_pull.h"

namespace ftasim::engine {

// A soft six-degree-of-freedom constraint between the bases of two multibodies (arriving A and
// receiving B, link -1 on both: a body's modules are links on fixed joints, so its base carries
// the whole rigid body). It draws pivot_A (a point fixed in A) onto pivot_B (fixed in B) and
// turns A's reference frame onto B's.
//
// Rows, rebuilt every step from the state Bullet hands the solver (poses at the start of the
// step, velocities already advanced by this step's forces):
// - Targets: each row asks for the relative velocity that one implicit (backward) Euler step of
//   the critically damped spring-damper x'' = -w^2 x - 2 z w x' gives from the present error and
//   relative velocity, v+ = (v - h w^2 x) / (1 + 2 z w h + w^2 h^2). Bullet's own row Jacobian
//   and effective mass then turn that into an impulse, so the relative motion follows the law
//   whatever the bodies weigh, and the approach converges to the continuous law as h -> 0 (the
//   step only enters through the integrator's O(w h) error). No ERP or CFM: Bullet's ERP pull
//   (btMultiBodyFixedConstraint) removes a fixed fraction of the error per step, so its time
//   constant is h / erp and changes with the step.
// - Directions: linear rows 0..2 act at one world point, A's pivot, on both bodies (force on A,
//   the opposite force at the same point on B), so the pair's linear and angular momentum are
//   kept; angular rows 3..5 are pure torques, opposite on the two. Row 0 points along the
//   velocity change the law asks for (row 3 likewise for the angular velocity), rows 1, 2 (4, 5)
//   complete an orthonormal frame.
// - Bounds: the solver clamps each row's accumulated impulse to its own [-b_i h, b_i h]; with
//   b_0 = sqrt(1 - 2 s^2) F and b_1 = b_2 = s F (s = kCrossShare) every impulse in that box has
//   norm at most F h, so |F| <= force_N holds whatever the solver does (torques the same). The
//   main row gets 96 % of the bound along the direction the law pushes, the cross rows enough
//   to correct what the bodies' coupled response (B turns under a force off its com) adds
//   across it. A box of +-F/sqrt(3) on fixed axes would keep the norm too, at 58 % of the pull.
class SlotPullConstraint : public btMultiBodyConstraint {
 public:
  // Share of the force (torque) bound each cross row gets.
  static constexpr double kCrossShare = 0.2;

  // pivot_in_A, pivot_in_B: base-frame points of A and B that the pull brings together;
  // frame_in_A, frame_in_B: rotations from each base frame to the body frames that the pull
  // aligns (base coordinates of the frame's axes).
  SlotPullConstraint(btMultiBody* arriving, btMultiBody* receiving, const btVector3& pivot_in_A,
                     const btVector3& pivot_in_B, const btQuaternion& frame_in_A, const btQuaternion& frame_in_B,
                     const SlotPullLaw& law);

  void finalizeMultiDof() override;
  int getIslandIdA() const override;
  int getIslandIdB() const override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;
  void debugDraw(class btIDebugDraw*) override {}

  // What the last solve applied to A (B got the opposite force at the same point and the
  // opposite torque): the rows' impulses over the step, world frame. Zero before the first step.
  btVector3 applied_force_N() const;
  btVector3 applied_torque_Nm() const;
  // Row `row`'s impulse over the step: N (rows 0..2) or N m (3..5); within +-row_bound(row).
  double applied_load(int row) const;
  // The per-row bound on the force (rows 0..2) or torque (3..5), N or N m.
  double row_bound(int row) const;

 private:
  btVector3 pivot_in_A_, pivot_in_B_;
  btQuaternion frame_in_A_, frame_in_B_;
  SlotPullLaw law_;
  // Each row's world direction and the step it was built for (to turn impulses back into
  // forces); written by createConstraintRows.
  std::array<btVector3, 6> row_normal_W_;
  double step_s_ = 0;
};

}  // namespace ftasim::engine
