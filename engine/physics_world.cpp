// PhysicsWorld: Bullet's btMultiBodyDynamicsWorld set up for flight (no damping, no sleeping, finite ground).
#include "engine/physics_world.h"

#include <vector>

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"

static_assert(sizeof(btScalar) == 8, "ftasim needs Bullet's double-precision build (pkg-config bullet-float64)");

namespace ftasim::engine {

namespace {
btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d eig(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btQuaternion bt(const Eigen::Quaterniond& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
Eigen::Quaterniond eig(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()); }

constexpr int kGroundGroup = 1;
constexpr int kBodyGroup = 2;
}  // namespace

struct PhysicsWorld::Impl {
  double dt_s;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btBoxShape> ground_shape;
  std::unique_ptr<btRigidBody> ground;
  std::unique_ptr<btDefaultMotionState> ground_motion;
  struct Body {
    std::unique_ptr<btMultiBody> multibody;
    std::unique_ptr<btMultiBodyLinkCollider> collider;
    std::unique_ptr<btCompoundShape> compound;
    std::unique_ptr<btConvexHullShape> module_shape;
    Eigen::Matrix3d principal_axes_B;  // R_BP
  };
  std::vector<Body> bodies;

  explicit Impl(double dt) : dt_s(dt) {}
  ~Impl() {
    for (auto& b : bodies) {
      world.removeCollisionObject(b.collider.get());
      world.removeMultiBody(b.multibody.get());
    }
    if (ground) world.removeRigidBody(ground.get());
  }
};

PhysicsWorld::PhysicsWorld(double dt_s, const GroundDef& ground) : impl_(std::make_unique<Impl>(dt_s)) {
  auto& w = impl_->world;
  w.setGravity(btVector3(0, 0, -9.80665));
  // Keep the solver's order fixed: determinism across runs (PITFALLS.md).
  w.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  impl_->ground_shape = std::make_unique<btBoxShape>(btVector3(ground.half_extent_m, ground.half_extent_m, 0.5));
  btTransform at;
  at.setIdentity();
  at.setOrigin(btVector3(0, 0, -0.5));  // top face at z = 0
  impl_->ground_motion = std::make_unique<btDefaultMotionState>(at);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, impl_->ground_motion.get(), impl_->ground_shape.get());
  info.m_friction = ground.friction;
  impl_->ground = std::make_unique<btRigidBody>(info);
  w.addRigidBody(impl_->ground.get(), kGroundGroup, kBodyGroup);
}

PhysicsWorld::~PhysicsWorld() = default;

int PhysicsWorld::add_body(const BodyModel& body, const BodyState& initial) {
  Impl::Body b;
  b.principal_axes_B = body.principal_axes_B;
  const Eigen::Vector3d& moments = body.principal_moments_kgm2;
  b.multibody = std::make_unique<btMultiBody>(0, body.mass_kg(), bt(moments), false, false);
  btMultiBody& mb = *b.multibody;
  // Bullet's defaults distort free flight: damping 0.04, a 100 (m|rad)/s speed clamp, sleeping.
  mb.setLinearDamping(0.0);
  mb.setAngularDamping(0.0);
  mb.setMaxCoordinateVelocity(1e6);
  mb.setCanSleep(false);
  mb.setUseGyroTerm(true);
  mb.setHasSelfCollision(false);
  mb.finalizeMultiDof();  // sizes the velocity buffers: before any velocity is set

  const Eigen::Quaterniond q_WP(initial.q_WB.toRotationMatrix() * body.principal_axes_B);
  mb.setBasePos(bt(initial.com_W));
  mb.setWorldToBaseRot(bt(q_WP.inverse()));  // Bullet stores the base's rotation from world to base
  mb.setBaseVel(bt(initial.velocity_W));
  mb.setBaseOmega(bt(initial.omega_W));

  // One tetrahedron per module, shared; each child placed in the principal frame P.
  b.module_shape = std::make_unique<btConvexHullShape>();
  const double module_r = body.module_circumradius_m;
  for (const auto& p : assembly::vertex_directions()) b.module_shape->addPoint(bt(module_r * p), false);
  b.module_shape->recalcLocalAabb();
  b.module_shape->setMargin(0.002);
  b.compound = std::make_unique<btCompoundShape>(true, static_cast<int>(body.modules.size()));
  const Eigen::Matrix3d R_PB = body.principal_axes_B.transpose();
  const Eigen::Quaterniond q_PB(R_PB);
  for (const auto& c : body.module_centres_B) {
    btTransform child;
    child.setOrigin(bt(Eigen::Vector3d(R_PB * c)));
    child.setRotation(bt(q_PB));
    b.compound->addChildShape(child, b.module_shape.get());
  }
  b.collider = std::make_unique<btMultiBodyLinkCollider>(&mb, -1);
  b.collider->setCollisionShape(b.compound.get());
  btTransform pose;
  pose.setOrigin(bt(initial.com_W));
  pose.setRotation(bt(q_WP));
  b.collider->setWorldTransform(pose);
  b.collider->setFriction(0.8);
  impl_->world.addCollisionObject(b.collider.get(), kBodyGroup, kGroundGroup | kBodyGroup);
  mb.setBaseCollider(b.collider.get());
  impl_->world.addMultiBody(&mb);
  impl_->bodies.push_back(std::move(b));
  return static_cast<int>(impl_->bodies.size()) - 1;
}

BodyState PhysicsWorld::state(int body) const {
  const Impl::Body& b = impl_->bodies[body];
  const btMultiBody& mb = *b.multibody;
  BodyState s;
  s.com_W = eig(mb.getBasePos());
  const Eigen::Quaterniond q_WP = eig(mb.getWorldToBaseRot()).inverse();
  s.q_WB = Eigen::Quaterniond(q_WP.toRotationMatrix() * b.principal_axes_B.transpose()).normalized();
  s.velocity_W = eig(mb.getBaseVel());
  s.omega_W = eig(mb.getBaseOmega());
  return s;
}

void PhysicsWorld::apply(int body, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W) {
  btMultiBody& mb = *impl_->bodies[body].multibody;
  mb.addBaseForce(bt(force_W));
  mb.addBaseTorque(bt(torque_W));
}

void PhysicsWorld::step() {
  // Exactly one internal step per call: forces are cleared once per call, not per substep.
  impl_->world.stepSimulation(impl_->dt_s, 0, impl_->dt_s);
}

BulletMassReadback PhysicsWorld::readback(int body) const {
  const Impl::Body& b = impl_->bodies[body];
  const btMultiBody& mb = *b.multibody;
  BulletMassReadback r;
  r.mass_kg = mb.getBaseMass();
  r.inertia_diag_kgm2 = eig(mb.getBaseInertia());
  const Eigen::Matrix3d R_WP = eig(mb.getWorldToBaseRot()).inverse().toRotationMatrix();
  r.inertia_W_kgm2 = R_WP * r.inertia_diag_kgm2.asDiagonal() * R_WP.transpose();
  r.collider_children = b.compound->getNumChildShapes();
  return r;
}

bool PhysicsWorld::touches_ground(int body) const {
  const btCollisionObject* collider = impl_->bodies[body].collider.get();
  const btCollisionObject* ground = impl_->ground.get();
  btDispatcher* d = impl_->world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    const bool pair = (m->getBody0() == collider && m->getBody1() == ground) ||
                      (m->getBody0() == ground && m->getBody1() == collider);
    if (!pair) continue;
    for (int c = 0; c < m->getNumContacts(); ++c)
      if (m->getContactPoint(c).getDistance() <= 0.001) return true;
  }
  return false;
}

}  // namespace ftasim::engine
