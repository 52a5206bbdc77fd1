// SlotPullConstraint: six rows per step from the spring-damper law, each with its own impulse bound.
#include "engine/bullet/slot_pull_constraint.h"

#include <cmath>
#include <cstddef>

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "engine/bullet/bt_eigen.h"
#include "engine/rotation_vector.h"

namespace ftasim::engine {
namespace {

constexpr int kRows = 6;

// An orthonormal frame whose first axis is `along` (when it has a direction; else `fallback`,
// itself a unit vector): the main row and its two cross rows.
void row_frame(const btVector3& along, const btVector3& fallback, btVector3 frame[3]) {
  const btScalar n = along.length();
  // Below this the law asks for no change worth a direction: no row's bound can be reached.
  frame[0] = n > btScalar(1e-15) ? along / n : fallback;
  btPlaneSpace1(frame[0], frame[1], frame[2]);
}

int island_of(const btMultiBody* body) {
  if (const btMultiBodyLinkCollider* c = body->getBaseCollider()) return c->getIslandTag();
  for (int i = 0; i < body->getNumLinks(); ++i)
    if (const btMultiBodyLinkCollider* c = body->getLink(i).m_collider) return c->getIslandTag();
  return -1;
}

}  // namespace

SlotPullConstraint::SlotPullConstraint(btMultiBody* arriving, btMultiBody* receiving, const btVector3& pivot_in_A,
                                       const btVector3& pivot_in_B, const btQuaternion& frame_in_A,
                                       const btQuaternion& frame_in_B, const SlotPullLaw& law)
    // MULTIBODY_CONSTRAINT_FIXED: a fixed joint made soft, the nearest of Bullet's types (which
    // only its serialisation and its Python bindings read).
    : btMultiBodyConstraint(arriving, receiving, -1, -1, kRows, false, MULTIBODY_CONSTRAINT_FIXED),
      pivot_in_A_(pivot_in_A),
      pivot_in_B_(pivot_in_B),
      frame_in_A_(frame_in_A),
      frame_in_B_(frame_in_B),
      law_(law) {
  for (btVector3& n : row_normal_W_) n.setZero();
  // The rows' Jacobians live in the solver's own arrays (fillMultiBodyConstraint computes them),
  // so only the applied impulses, one per row, are stored here.
  m_data.resize(kRows);
  for (int i = 0; i < kRows; ++i) m_data[i] = 0;
}

void SlotPullConstraint::finalizeMultiDof() {}  // nothing sized by the bodies' dofs

int SlotPullConstraint::getIslandIdA() const { return island_of(m_bodyA); }
int SlotPullConstraint::getIslandIdB() const { return island_of(m_bodyB); }

double SlotPullConstraint::row_bound(int row) const {
  const double bound = row < 3 ? law_.force_N : law_.torque_Nm;
  const double s = kCrossShare;
  return (row % 3 == 0 ? std::sqrt(1.0 - 2.0 * s * s) : s) * bound;
}

void SlotPullConstraint::createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                                              const btContactSolverInfo& info) {
  const btScalar h = info.m_timeStep;
  step_s_ = h;
  // Poses at the start of the step; velocities as Bullet hands them to the solver, already
  // advanced by this step's applied forces and gravity (btMultiBodyDynamicsWorld::solveExternalForces).
  const btVector3 p_W = m_bodyA->localPosToWorld(-1, pivot_in_A_);   // where the linear rows act
  const btVector3 slot_W = m_bodyB->localPosToWorld(-1, pivot_in_B_);
  const btQuaternion q_A = m_bodyA->getWorldToBaseRot().inverse() * frame_in_A_;
  const btQuaternion q_B = m_bodyB->getWorldToBaseRot().inverse() * frame_in_B_;
  const btVector3 w_A = m_bodyA->getBaseOmega(), w_B = m_bodyB->getBaseOmega();
  // The two bodies' velocities at the one point the linear rows use: what their Jacobians read.
  const btVector3 v_rel = (m_bodyA->getBaseVel() + w_A.cross(p_W - m_bodyA->getBasePos())) -
                          (m_bodyB->getBaseVel() + w_B.cross(p_W - m_bodyB->getBasePos()));
  const btVector3 w_rel = w_A - w_B;
  const btVector3 e = p_W - slot_W;
  const btVector3 theta = bt(rotation_vector(eig(q_A * q_B.inverse())));  // from B's frame to A's, world
  // One backward Euler step of the spring-damper from here: the relative velocities to end with.
  const btScalar w = law_.frequency_rad_s, z = law_.damping_ratio;
  const btScalar den = 1 + 2 * z * w * h + w * w * h * h;
  const btVector3 v_target = (v_rel - (h * w * w) * e) / den;
  const btVector3 w_target = (w_rel - (h * w * w) * theta) / den;
  const btVector3 fallback = m_bodyB->localDirToWorld(-1, btVector3(1, 0, 0));
  row_frame(v_target - v_rel, fallback, &row_normal_W_[0]);
  row_frame(w_target - w_rel, fallback, &row_normal_W_[3]);

  const btVector3 zero(0, 0, 0);
  for (int i = 0; i < kRows; ++i) {
    btMultiBodySolverConstraint& row = rows.expandNonInitializing();
    row.m_orgConstraint = this;
    row.m_orgDofIndex = i;
    row.m_relpos1CrossNormal.setZero();
    row.m_contactNormal1.setZero();
    row.m_relpos2CrossNormal.setZero();
    row.m_contactNormal2.setZero();
    row.m_angularComponentA.setZero();
    row.m_angularComponentB.setZero();
    row.m_solverBodyIdA = data.m_fixedBodyId;  // both sides are multibodies: no rigid solver body
    row.m_solverBodyIdB = data.m_fixedBodyId;
    row.m_overrideNumSolverIterations = -1;
    row.m_frictionIndex = -1;
    const btVector3& n = row_normal_W_[static_cast<std::size_t>(i)];
    const btScalar bound = btScalar(row_bound(i)) * h;
    // posError 0: no ERP term; the whole target is the desired velocity (Bullet then sets
    // rhs = (desired - J u) / (J M^-1 J^T), cfm 0).
    if (i < 3)
      fillMultiBodyConstraint(row, data, nullptr, nullptr, zero, n, p_W, p_W, 0, info, -bound, bound, false, 1, false,
                              n.dot(v_target));
    else
      fillMultiBodyConstraint(row, data, nullptr, nullptr, n, zero, p_W, p_W, 0, info, -bound, bound, true, 1, false,
                              n.dot(w_target));
  }
}

double SlotPullConstraint::applied_load(int row) const { return step_s_ > 0 ? m_data[row] / step_s_ : 0.0; }

btVector3 SlotPullConstraint::applied_force_N() const {
  btVector3 f(0, 0, 0);
  if (step_s_ <= 0) return f;
  for (int i = 0; i < 3; ++i) f += row_normal_W_[static_cast<std::size_t>(i)] * (m_data[i] / step_s_);
  return f;
}

btVector3 SlotPullConstraint::applied_torque_Nm() const {
  btVector3 t(0, 0, 0);
  if (step_s_ <= 0) return t;
  for (int i = 3; i < kRows; ++i) t += row_normal_W_[static_cast<std::size_t>(i)] * (m_data[i] / step_s_);
  return t;
}

}  // namespace ftasim::engine
