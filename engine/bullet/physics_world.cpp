// PhysicsWorld: Bullet's btMultiBodyDynamicsWorld set up for flight (no damping, no sleeping, finite ground), one per shard of the bodies.
#include "engine/bullet/physics_world.h"
#include "engine/bullet/physics_world_impl.h"
#include "assembly/gravity.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <limits>
#include <unordered_set>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyInplaceSolverIslandCallback.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"
#include "engine/bullet/bt_eigen.h"
#include "engine/bullet/shard_layout.h"
#include "engine/bullet/slot_pull_constraint.h"
#include "engine/demand.h"
#include "engine/state_hash.h"

namespace ftasim::engine {

using namespace world_parts;

namespace {
// Bullet's defaults distort free flight: damping 0.04, a 100 (m|rad)/s speed clamp, sleeping.
void set_up_for_flight(btMultiBody& mb) {
  mb.setLinearDamping(0.0);
  mb.setAngularDamping(0.0);
  mb.setMaxCoordinateVelocity(1e6);
  mb.setCanSleep(false);
  mb.setUseGyroTerm(true);
  mb.setHasSelfCollision(false);
}

// Drops the broadphase pairs (and with them the contact manifolds) between two bodies.
struct DropPairs : btOverlapCallback {
  int a, b;
  DropPairs(int a_, int b_) : a(a_), b(b_) {}
  bool processOverlap(btBroadphasePair& pair) override {
    const int i0 = body_of(pair.m_pProxy0), i1 = body_of(pair.m_pProxy1);
    return (i0 == a && i1 == b) || (i0 == b && i1 == a);
  }
};

// Collects the proxies of one body that a broadphase query meets.
struct ProxiesOfBody : btBroadphaseAabbCallback {
  int body;
  std::vector<btBroadphaseProxy*> found;
  explicit ProxiesOfBody(int b) : body(b) {}
  bool process(const btBroadphaseProxy* proxy) override {
    if (body_of(proxy) == body) found.push_back(const_cast<btBroadphaseProxy*>(proxy));
    return true;
  }
};
}  // namespace

namespace {
// Bullet keeps a convex shape's margin inside a box's and a cylinder's extents (their surfaces
// stay where they are given), rounding their edges by it: 5 mm rather than its 4 cm default.
constexpr double kObstacleMargin_m = 0.005;
}  // namespace

PhysicsWorld::PhysicsWorld(double dt_s, const GroundDef& ground) : impl_(std::make_unique<Impl>(dt_s)) {
  impl_->ground_shape = std::make_unique<btBoxShape>(btVector3(ground.half_extent_m, ground.half_extent_m, 0.5));
  impl_->ground_friction = ground.friction;
  for (const scenario::Obstacle& o : ground.obstacles) {
    btTransform at;
    at.setIdentity();
    at.setOrigin(btVector3(o.centre_m[0], o.centre_m[1], o.centre_m[2]));
    std::unique_ptr<btConvexInternalShape> shape;
    double smallest_m = 0.0;  // its smallest half-extent: the margin stays well inside it
    if (o.shape == scenario::ObstacleShape::Box) {
      shape = std::make_unique<btBoxShape>(btVector3(0.5 * o.size_m[0], 0.5 * o.size_m[1], 0.5 * o.size_m[2]));
      at.setRotation(btQuaternion(btVector3(0, 0, 1), o.yaw_deg * (SIMD_PI / 180.0)));
      smallest_m = 0.5 * std::min({o.size_m[0], o.size_m[1], o.size_m[2]});
    } else {
      shape = std::make_unique<btCylinderShapeZ>(btVector3(o.radius_m, o.radius_m, 0.5 * o.height_m));
      smallest_m = std::min(o.radius_m, 0.5 * o.height_m);
    }
    shape->setMargin(std::min(kObstacleMargin_m, 0.5 * smallest_m));
    impl_->obstacle_shapes.push_back(std::move(shape));
    impl_->obstacle_poses.push_back(at);
  }
  impl_->add_shards(1);
}

PhysicsWorld::~PhysicsWorld() = default;


int PhysicsWorld::add_body_at(int index, const BodyModel& body, const BodyState& initial,
                              scenario::Representation representation) {
  if (index < static_cast<int>(impl_->bodies.size())) throw StateFileError("damaged: body indices out of order");
  impl_->bodies.resize(static_cast<std::size_t>(index));  // the ones between: removed before the state was saved
  return add_body(body, initial, representation);
}

int PhysicsWorld::add_body(const BodyModel& body, const BodyState& initial, scenario::Representation representation) {
  Impl::Body b;
  b.links = representation == scenario::Representation::Links && body.modules.size() > 1;
  for (const auto& m : body.module_mass_B) b.module_com_B.push_back(m.com_m);
  b.module_shape = std::make_unique<btConvexHullShape>();
  for (const auto& p : assembly::vertex_directions()) b.module_shape->addPoint(bt(body.module_circumradius_m * p), false);
  b.module_shape->recalcLocalAabb();
  b.module_shape->setMargin(kModuleColliderMargin_m);
  const Eigen::Matrix3d R_WB = initial.q_WB.toRotationMatrix();

  // Principal axes of one link's (or the collapsed body's) inertia, as a proper rotation in B.
  const auto principal = [](const Eigen::Matrix3d& inertia, Eigen::Vector3d& moments) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia);
    moments = solver.eigenvalues();
    Eigen::Matrix3d axes = solver.eigenvectors();
    if (axes.determinant() < 0) axes.col(2) *= -1.0;
    return axes;
  };
  std::vector<Eigen::Matrix3d> link_axes_B;  // per tree position
  std::vector<Eigen::Vector3d> link_moments;
  if (b.links) {
    const std::size_t n = body.tree_order.size();
    link_axes_B.resize(n);
    link_moments.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      link_axes_B[i] = principal(body.module_mass_B[body.tree_order[i]].inertia_kgm2, link_moments[i]);
    b.base_axes_B = link_axes_B[0];
    b.base_offset_B = body.module_mass_B[0].com_m;
    b.multibody = std::make_unique<btMultiBody>(static_cast<int>(n) - 1, body.module_mass_B[0].mass_kg,
                                                bt(link_moments[0]), false, false);
    b.link_of_module.assign(n, -1);
    std::vector<int> position_of_module(n);
    for (std::size_t i = 0; i < n; ++i) position_of_module[body.tree_order[i]] = static_cast<int>(i);
    for (std::size_t i = 1; i < n; ++i) {
      const int module = body.tree_order[i];
      const int parent_pos = position_of_module[body.tree_parent[module]];
      b.link_of_module[module] = static_cast<int>(i) - 1;
      const Eigen::Matrix3d& R_Bp = link_axes_B[parent_pos];
      const Eigen::Matrix3d& R_Bc = link_axes_B[i];
      // Child frame from parent frame: v_c = R_Bc^T R_Bp v_p; the joint's pivot sits at the child's com.
      const Eigen::Quaterniond rot_parent_to_this(R_Bc.transpose() * R_Bp);
      const Eigen::Vector3d offset_p =
          R_Bp.transpose() * (body.module_mass_B[module].com_m - body.module_mass_B[body.tree_order[parent_pos]].com_m);
      b.multibody->setupFixed(static_cast<int>(i) - 1, body.module_mass_B[module].mass_kg, bt(link_moments[i]),
                              parent_pos - 1, bt(rot_parent_to_this), bt(offset_p), btVector3(0, 0, 0));
    }
  } else {
    b.base_axes_B = body.principal_axes_B;
    b.multibody = std::make_unique<btMultiBody>(0, body.mass_kg(), bt(body.principal_moments_kgm2), false, false);
  }
  b.q_base_B = Eigen::Quaterniond(Eigen::Matrix3d(b.base_axes_B.transpose())).normalized();
  btMultiBody& mb = *b.multibody;
  set_up_for_flight(mb);
  mb.finalizeMultiDof();  // sizes the velocity buffers: before any velocity is set

  const Eigen::Vector3d base_pos = initial.com_W + R_WB * b.base_offset_B;
  const Eigen::Quaterniond q_W_base(R_WB * b.base_axes_B);
  mb.setBasePos(bt(base_pos));
  mb.setWorldToBaseRot(bt(q_W_base.inverse()));  // Bullet stores the base's rotation from world to base
  mb.setBaseVel(bt(Eigen::Vector3d(initial.velocity_W + initial.omega_W.cross(base_pos - initial.com_W))));
  mb.setBaseOmega(bt(initial.omega_W));

  // Colliders: one tetrahedron per module, shared.
  const int index = static_cast<int>(impl_->bodies.size());
  const auto add_collider = [&](int link, const btTransform& pose, btCollisionShape* shape) {
    auto c = std::make_unique<btMultiBodyLinkCollider>(&mb, link);
    c->setUserIndex(index);  // the filter and the contact queries map colliders to bodies by it
    c->setCollisionShape(shape);
    c->setWorldTransform(pose);
    c->setFriction(0.8);
    return c;
  };
  if (b.links) {
    // Each link's collider is its module's tetrahedron, which is centred on the module's
    // centroid, not on its com: a one-child compound places it in the link frame.
    for (std::size_t i = 0; i < body.tree_order.size(); ++i) {
      const int module = body.tree_order[i];
      const int link = static_cast<int>(i) - 1;
      const Eigen::Matrix3d R_link_B = link_axes_B[i].transpose();
      btTransform child;
      child.setOrigin(bt(Eigen::Vector3d(R_link_B * (body.module_centres_B[module] - body.module_mass_B[module].com_m))));
      child.setRotation(bt(Eigen::Quaterniond(R_link_B)));
      auto shape = std::make_unique<btCompoundShape>(false, 1);
      shape->addChildShape(child, b.module_shape.get());
      btTransform pose;
      pose.setOrigin(bt(Eigen::Vector3d(initial.com_W + R_WB * body.module_mass_B[module].com_m)));
      pose.setRotation(bt(Eigen::Quaterniond(R_WB * link_axes_B[i])));
      auto c = add_collider(link, pose, shape.get());
      b.link_shapes.push_back(std::move(shape));
      if (link < 0) {
        b.collider = std::move(c);
        mb.setBaseCollider(b.collider.get());
      } else {
        mb.getLink(link).m_collider = c.get();
        b.link_colliders.push_back(std::move(c));
      }
    }
  } else {
    b.compound = std::make_unique<btCompoundShape>(true, static_cast<int>(body.modules.size()));
    const Eigen::Matrix3d R_PB = b.base_axes_B.transpose();
    const Eigen::Quaterniond q_PB(R_PB);
    for (const auto& c : body.module_centres_B) {
      btTransform child;
      child.setOrigin(bt(Eigen::Vector3d(R_PB * c)));
      child.setRotation(bt(q_PB));
      b.compound->addChildShape(child, b.module_shape.get());
    }
    btTransform pose;
    pose.setOrigin(bt(base_pos));
    pose.setRotation(bt(q_W_base));
    b.collider = add_collider(-1, pose, b.compound.get());
    mb.setBaseCollider(b.collider.get());
  }
  // The bounding sphere about the base that the shards' proximity pass grows (shard_layout.h).
  double radius_m = 0;
  for (const Eigen::Vector3d& c : body.module_centres_B) radius_m = std::max(radius_m, (c - b.base_offset_B).norm());
  radius_m += body.module_circumradius_m + kModuleColliderMargin_m;
  b.reach_m = radius_m + contact_margin_m(radius_m);
  Impl& w = *impl_;
  w.bodies.push_back(std::move(b));
  ++w.live_bodies;
  // A new body goes into the shard with the fewest (of those, the lowest); the proximity pass
  // before the next step moves it to any body it may touch.
  int shard = 0;
  for (int k = 1; k < static_cast<int>(w.shards.size()); ++k)
    if (w.shards[static_cast<std::size_t>(k)]->live < w.shards[static_cast<std::size_t>(shard)]->live) shard = k;
  for (auto& s : w.shards) s->members.reserve(w.bodies.size());
  w.attach(index, shard);
  // Sized here, not in step(): the ground contacts, the shards' passes and their moves then
  // allocate nothing (a body is listed in a shard's `grounded` at most once).
  const std::size_t n = w.bodies.size();
  w.ground_contacts.resize(n);
  w.obstacle_contacts.resize(n);
  w.spheres.resize(n);
  w.base_copies.resize(n);
  w.base_loads.resize(n);
  w.copy_base(n - 1);
  w.spheres[n - 1] = {eig(mb.getBasePos()), w.bodies.back().reach_m};
  if (w.shards.size() > 1) w.grow(*w.shards[static_cast<std::size_t>(shard)], index);
  w.stamp.resize(n, 0);
  for (auto* v : {&w.near_a, &w.near_b, &w.seeds, &w.component}) v->reserve(n);
  for (auto& s : w.shards) {
    s->grounded.reserve(n);
    s->members.reserve(n);
  }
  ++w.added;
  return index;
}


bool PhysicsWorld::has_links(int body) const { return impl_->live(body).links; }

void PhysicsWorld::remove_body(int body) {
  impl_->remove(body);
  // Indices are not reused: a switch for a pair with this body can never matter again.
  std::erase_if(impl_->filter.disabled, [body](std::uint64_t key) {
    return static_cast<int>(key >> 32) == body || static_cast<int>(key & 0xffffffffu) == body;
  });
}

bool PhysicsWorld::removed(int body) const { return !impl_->bodies.at(static_cast<std::size_t>(body)).multibody; }

int PhysicsWorld::bodies_added() const { return static_cast<int>(impl_->bodies.size()); }

void PhysicsWorld::set_pair_collision(int body_a, int body_b, bool collide) {
  impl_->live(body_a);
  impl_->live(body_b);
  if (body_a == body_b) return;  // a body's own colliders never pair
  // Bodies in two shards have no pairs to drop or find: the switch alone is kept, for when they share one.
  const bool together = impl_->live(body_a).shard == impl_->live(body_b).shard;
  Shard& shard = impl_->shard_of(body_a);
  btOverlappingPairCache* cache = shard.world.getPairCache();
  const std::uint64_t key = pair_key(body_a, body_b);
  if (!collide) {
    if (!impl_->filter.disabled.insert(key).second || !together) return;
    // The filter only sees new pairs: the ones the broadphase holds already go now.
    DropPairs drop(body_a, body_b);
    cache->processAllOverlappingPairs(&drop, shard.world.getDispatcher());
    return;
  }
  if (impl_->filter.disabled.erase(key) == 0 || !together) return;
  // The broadphase looks for new pairs only where a proxy's (fattened) box moves, so pairs that
  // overlap already would be missed until then: query every leaf box of one body against the
  // tree, as the broadphase itself would, and add the pairs with the other.
  const std::vector<btMultiBodyLinkCollider*> mine = impl_->colliders(body_a);
  for (btMultiBodyLinkCollider* c : mine) {
    btBroadphaseProxy* proxy = c->getBroadphaseHandle();
    const btDbvtVolume& box = static_cast<btDbvtProxy*>(proxy)->leaf->volume;
    ProxiesOfBody query(body_b);
    shard.broadphase.aabbTest(box.Mins(), box.Maxs(), query);
    for (btBroadphaseProxy* other : query.found) cache->addOverlappingPair(proxy, other);
  }
}

bool PhysicsWorld::touches(int body_a, int body_b) const {
  impl_->live(body_a);
  impl_->live(body_b);
  if (impl_->live(body_a).shard != impl_->live(body_b).shard) return false;  // no contact joins two shards
  btDispatcher* d = impl_->shard_of(body_a).world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    const int i0 = body_of(m->getBody0()), i1 = body_of(m->getBody1());
    if (!((i0 == body_a && i1 == body_b) || (i0 == body_b && i1 == body_a))) continue;
    for (int c = 0; c < m->getNumContacts(); ++c)
      if (m->getContactPoint(c).getDistance() <= 0.001) return true;
  }
  return false;
}

WorldCounts PhysicsWorld::counts() const {
  WorldCounts c;
  c.bodies_live = impl_->live_bodies;
  for (const auto& s : impl_->shards) {
    // each shard's ground and obstacles (as many in every shard) ...
    c.collision_objects += s->world.getNumCollisionObjects() - 1 - static_cast<int>(s->obstacles.size());
    c.overlapping_pairs += s->world.getPairCache()->getNumOverlappingPairs();
    c.multibody_constraints += s->world.getNumMultiBodyConstraints();
  }
  ++c.collision_objects;  // ... counted once: the world has one ground
  return c;
}

PullId PhysicsWorld::add_pull(int arriving, int receiving, const SlotPullDef& pull) {
  const PullId id{static_cast<std::int32_t>(impl_->pulls.size())};
  restore_pull(id, arriving, receiving, pull);
  return id;
}

void PhysicsWorld::restore_pull(PullId id, int arriving, int receiving, const SlotPullDef& pull) {
  const int handle = id.value;
  assert(arriving != receiving);
  Impl& w = *impl_;
  const Impl::Body& a = w.live(arriving);
  const Impl::Body& r = w.live(receiving);
  if (handle < 0 || (handle < static_cast<int>(w.pulls.size()) && w.pulls[static_cast<std::size_t>(handle)].constraint))
    throw StateFileError("damaged: a pull handle is given twice");
  // Bullet's base frame of each body: R_W,base = R_WB base_axes_B, the base at the com plus
  // base_offset_B. The arriving com and its slot point, and frame B, in those base frames.
  const Eigen::Vector3d pivot_in_A = a.base_axes_B.transpose() * -a.base_offset_B;
  const Eigen::Vector3d pivot_in_B = r.base_axes_B.transpose() * (pull.slot_com_B - r.base_offset_B);
  if (handle >= static_cast<int>(w.pulls.size())) w.pulls.resize(static_cast<std::size_t>(handle) + 1);
  w.moving_pulls.reserve(w.pulls.size());
  Impl::Pull& p = w.pulls[static_cast<std::size_t>(handle)];
  p.constraint = std::make_unique<SlotPullConstraint>(a.multibody.get(), r.multibody.get(), bt(pivot_in_A),
                                                      bt(pivot_in_B), bt(a.q_base_B), bt(r.q_base_B), pull.law);
  p.arriving = arriving;
  p.receiving = receiving;
  // A pull joins two multibodies in one Bullet world: the two bodies (and whatever may touch
  // them) into one shard first.
  if (a.shard != r.shard) w.unite(arriving);
  w.shard_of(arriving).world.addMultiBodyConstraint(p.constraint.get());
  p.in_world = true;
  ++w.added;
}

int PhysicsWorld::pulls_added() const { return static_cast<int>(impl_->pulls.size()); }
namespace {
Eigen::Vector3d eig3(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
btVector3 bt3(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

WorldState::Point point_state(const btManifoldPoint& p) {
  WorldState::Point o;
  o.local_a = eig3(p.m_localPointA);
  o.local_b = eig3(p.m_localPointB);
  o.world_a = eig3(p.m_positionWorldOnA);
  o.world_b = eig3(p.m_positionWorldOnB);
  o.normal_b = eig3(p.m_normalWorldOnB);
  o.lateral_1 = eig3(p.m_lateralFrictionDir1);
  o.lateral_2 = eig3(p.m_lateralFrictionDir2);
  o.distance_m = p.m_distance1;
  o.friction = p.m_combinedFriction;
  o.rolling_friction = p.m_combinedRollingFriction;
  o.spinning_friction = p.m_combinedSpinningFriction;
  o.restitution = p.m_combinedRestitution;
  o.impulse = p.m_appliedImpulse;
  o.previous_rhs = p.m_prevRHS;
  o.lateral_impulse_1 = p.m_appliedImpulseLateral1;
  o.lateral_impulse_2 = p.m_appliedImpulseLateral2;
  o.motion_1 = p.m_contactMotion1;
  o.motion_2 = p.m_contactMotion2;
  o.cfm_or_stiffness = p.m_contactCFM;  // a union with m_combinedContactStiffness1: the same bits
  o.erp_or_damping = p.m_contactERP;    // a union with m_combinedContactDamping1
  o.friction_cfm = p.m_frictionCFM;
  o.part_a = p.m_partId0;
  o.index_a = p.m_index0;
  o.part_b = p.m_partId1;
  o.index_b = p.m_index1;
  o.flags = p.m_contactPointFlags;
  o.lifetime = p.m_lifeTime;
  return o;
}

btManifoldPoint manifold_point(const WorldState::Point& o) {
  btManifoldPoint p(bt3(o.local_a), bt3(o.local_b), bt3(o.normal_b), o.distance_m);
  p.m_positionWorldOnA = bt3(o.world_a);
  p.m_positionWorldOnB = bt3(o.world_b);
  p.m_lateralFrictionDir1 = bt3(o.lateral_1);
  p.m_lateralFrictionDir2 = bt3(o.lateral_2);
  p.m_combinedFriction = o.friction;
  p.m_combinedRollingFriction = o.rolling_friction;
  p.m_combinedSpinningFriction = o.spinning_friction;
  p.m_combinedRestitution = o.restitution;
  p.m_appliedImpulse = o.impulse;
  p.m_prevRHS = o.previous_rhs;
  p.m_appliedImpulseLateral1 = o.lateral_impulse_1;
  p.m_appliedImpulseLateral2 = o.lateral_impulse_2;
  p.m_contactMotion1 = o.motion_1;
  p.m_contactMotion2 = o.motion_2;
  p.m_contactCFM = o.cfm_or_stiffness;
  p.m_contactERP = o.erp_or_damping;
  p.m_frictionCFM = o.friction_cfm;
  p.m_partId0 = o.part_a;
  p.m_index0 = o.index_a;
  p.m_partId1 = o.part_b;
  p.m_index1 = o.index_b;
  p.m_contactPointFlags = o.flags;
  p.m_lifeTime = o.lifetime;
  return p;
}

ManifoldKey manifold_key(const WorldState::Manifold& m) {
  ManifoldKey k;
  k.a = {m.body_a, m.link_a};
  k.b = {m.body_b, m.link_b};
  const WorldState::Point& p = m.points.front();
  k.part_a = p.part_a;
  k.index_a = p.index_a;
  k.part_b = p.part_b;
  k.index_b = p.index_b;
  return ordered(k);
}
}  // namespace
WorldState PhysicsWorld::save_state() const {
  const Impl& w = *impl_;
  WorldState s;
  s.bodies_added = static_cast<int>(w.bodies.size());
  s.pulls_added = static_cast<int>(w.pulls.size());
  s.shards = static_cast<int>(w.shards.size());
  for (const Impl::Body& b : w.bodies) {
    if (!b.multibody) continue;
    const btMultiBody& mb = *b.multibody;
    const btQuaternion q = mb.getWorldToBaseRot();
    s.bases.push_back({eig3(mb.getBasePos()), Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()), eig3(mb.getBaseVel()),
                       eig3(mb.getBaseOmega())});
    if (s.shards > 1) s.body_shards.push_back(b.shard);
  }
  std::vector<int> grounded;
  for (const auto& shard : w.shards) {
    const btDispatcher* d = shard->world.getDispatcher();
    for (int i = 0; i < d->getNumManifolds(); ++i) {
      const btPersistentManifold* m = const_cast<btDispatcher*>(d)->getManifoldByIndexInternal(i);
      if (m->getNumContacts() == 0) continue;
      const ColliderKey a = collider_key(m->getBody0()), b = collider_key(m->getBody1());
      WorldState::Manifold out{a.body, a.link, b.body, b.link, {}};
      for (int c = 0; c < m->getNumContacts(); ++c) out.points.push_back(point_state(m->getContactPoint(c)));
      s.manifolds.push_back(std::move(out));
    }
    grounded.insert(grounded.end(), shard->grounded.begin(), shard->grounded.end());
    // The pulls as each shard's solver takes them, shard after shard.
    for (int i = 0; i < shard->world.getNumMultiBodyConstraints(); ++i) {
      const btMultiBodyConstraint* c = shard->world.getMultiBodyConstraint(i);
      for (std::size_t h = 0; h < w.pulls.size(); ++h)
        if (w.pulls[h].constraint.get() == c) s.pull_order.push_back(static_cast<int>(h));
    }
  }
  std::sort(grounded.begin(), grounded.end());
  for (const int b : grounded) {
    // `grounded` lists the bodies near an obstacle too; their obstacle contact is found afresh
    // by the next step before anything reads it.
    const GroundContact& g = w.ground_contacts[static_cast<std::size_t>(b)];
    if (g.near()) s.grounds.push_back({b, g.touching, g.pushed, g.distance_m, g.point_W});
  }
  s.disabled_pairs.assign(w.filter.disabled.begin(), w.filter.disabled.end());
  std::sort(s.disabled_pairs.begin(), s.disabled_pairs.end());
  return s;
}

void PhysicsWorld::restore_state(const WorldState& s) {
  Impl& w = *impl_;
  if (static_cast<int>(w.bodies.size()) > s.bodies_added || static_cast<int>(w.pulls.size()) > s.pulls_added)
    throw StateFileError("damaged: more bodies or pulls than the state counts");
  if (s.shards < 1 || s.shards > kMaxShards || w.shards.size() != 1)
    throw StateFileError("damaged: the shard count is out of range");
  w.bodies.resize(static_cast<std::size_t>(s.bodies_added));  // the rest: removed before the state was saved
  w.pulls.resize(static_cast<std::size_t>(s.pulls_added));
  w.ground_contacts.assign(w.bodies.size(), GroundContact{});
  w.obstacle_contacts.assign(w.bodies.size(), ObstacleContact{});
  w.spheres.resize(w.bodies.size());
  w.stamp.resize(w.bodies.size(), 0);
  w.shards[0]->grounded.clear();
  // The bases exactly, then the colliders where Bullet's own step would put them.
  std::size_t k = 0;
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  for (Impl::Body& b : w.bodies) {
    if (!b.multibody) continue;
    if (k >= s.bases.size()) throw StateFileError("damaged: fewer body bases than bodies");
    const WorldState::Base& base = s.bases[k++];
    btMultiBody& mb = *b.multibody;
    mb.setBasePos(bt3(base.position));
    mb.setWorldToBaseRot(btQuaternion(base.world_to_base_xyzw[0], base.world_to_base_xyzw[1], base.world_to_base_xyzw[2],
                                      base.world_to_base_xyzw[3]));
    mb.setBaseVel(bt3(base.velocity));
    mb.setBaseOmega(bt3(base.omega));
    world_to_local.resize(mb.getNumLinks() + 1);
    local_origin.resize(mb.getNumLinks() + 1);
    mb.updateCollisionObjectWorldTransforms(world_to_local, local_origin);
  }
  if (k != s.bases.size()) throw StateFileError("damaged: more body bases than bodies");
  w.base_copies.resize(w.bodies.size());
  w.base_loads.assign(w.bodies.size(), Impl::BaseLoad{});
  for (std::size_t i = 0; i < w.bodies.size(); ++i)
    if (w.bodies[i].multibody) w.copy_base(i);
  // The shards as saved: each body into its own, then the pulls into their worlds as each
  // shard's solver took them (restore_pull put them all into the one world there was).
  if (s.shards > 1) {
    if (s.body_shards.size() != s.bases.size()) throw StateFileError("damaged: the body shards do not match the bodies");
    for (const int shard : s.body_shards)
      if (shard < 0 || shard >= s.shards) throw StateFileError("damaged: a body's shard is out of range");
    w.add_shards(s.shards);
    std::vector<int> live_list;
    for (std::size_t i = 0; i < w.bodies.size(); ++i)
      if (w.bodies[i].multibody) live_list.push_back(static_cast<int>(i));
    w.lay_out(live_list, s.body_shards);
    for (const int h : s.pull_order) {
      if (h < 0 || h >= static_cast<int>(w.pulls.size()) || !w.pulls[static_cast<std::size_t>(h)].constraint ||
          w.pulls[static_cast<std::size_t>(h)].in_world)
        throw StateFileError("damaged: the pulls do not match the pull order");
      Impl::Pull& p = w.pulls[static_cast<std::size_t>(h)];
      if (w.live(p.arriving).shard != w.live(p.receiving).shard)
        throw StateFileError("damaged: a pull joins bodies of two shards");
      w.shard_of(p.arriving).world.addMultiBodyConstraint(p.constraint.get());
      p.in_world = true;
    }
    w.moved = 0;
  } else if (!s.body_shards.empty()) {
    throw StateFileError("damaged: body shards without shards");
  }
  // The pulls as the solver takes them (restore_pull was called in this order).
  std::size_t order = 0;
  for (const auto& shard : w.shards)
    for (int i = 0; i < shard->world.getNumMultiBodyConstraints(); ++i, ++order) {
      if (order >= s.pull_order.size()) throw StateFileError("damaged: the pulls do not match the pull order");
      const int h = s.pull_order[order];
      if (h < 0 || h >= static_cast<int>(w.pulls.size()) ||
          w.pulls[static_cast<std::size_t>(h)].constraint.get() != shard->world.getMultiBodyConstraint(i))
        throw StateFileError("damaged: the pulls do not match the pull order");
    }
  if (order != s.pull_order.size()) throw StateFileError("damaged: the pulls do not match the pull order");
  for (const std::uint64_t key : s.disabled_pairs) {
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
    if (a < 0 || b <= a || b >= static_cast<int>(w.bodies.size()) || !w.bodies[static_cast<std::size_t>(a)].multibody ||
        !w.bodies[static_cast<std::size_t>(b)].multibody)
      throw StateFileError("damaged: a collision switch names a body that is not there");
    set_pair_collision(a, b, false);
  }
  // Bullet's collision detection where the colliders are now makes the pairs, the compound
  // children's algorithms and their manifolds; the saved points then replace what it found. A
  // saved manifold it did not find would lose every point to the next step's refresh (beyond
  // Bullet's breaking threshold where the colliders are now), and the engine's reading of the
  // ground contacts comes from `grounds`, as saved.
  std::vector<std::pair<ManifoldKey, btPersistentManifold*>> found;
  for (const auto& shard : w.shards) {
    shard->world.performDiscreteCollisionDetection();
    CountingDispatcher& d = shard->dispatcher;
    for (int i = 0; i < d.getNumManifolds(); ++i) {
      btPersistentManifold* m = d.getManifoldByIndexInternal(i);
      if (m->getNumContacts() > 0) found.emplace_back(manifold_key(m), m);
      m->clearManifold();
    }
  }
  for (const WorldState::Manifold& saved : s.manifolds) {
    if (saved.points.empty() || saved.points.size() > MANIFOLD_CACHE_SIZE)
      throw StateFileError("damaged: a contact manifold has no points or too many");
    const ManifoldKey key = manifold_key(saved);
    const auto it = std::find_if(found.begin(), found.end(), [&](const auto& f) { return f.first == key; });
    if (it == found.end()) continue;
    btPersistentManifold* m = it->second;
    if (collider_key(m->getBody0()) != ColliderKey{saved.body_a, saved.link_a}) continue;  // as Bullet orders the pair
    for (const WorldState::Point& p : saved.points) m->addManifoldPoint(manifold_point(p), true);
  }
  for (const auto& shard : w.shards) shard->dispatcher.sort_canonical();
  for (const WorldState::Ground& g : s.grounds) {
    if (g.body < 0 || g.body >= static_cast<int>(w.bodies.size())) throw StateFileError("damaged: a ground contact names no body");
    w.ground_contacts[static_cast<std::size_t>(g.body)] = GroundContact{g.touching, g.distance_m, g.pushed, g.point_W};
    const Impl::Body& b = w.bodies[static_cast<std::size_t>(g.body)];
    w.shards[static_cast<std::size_t>(b.multibody ? b.shard : 0)]->grounded.push_back(g.body);
  }
  if (w.shards.size() > 1) w.bound_all();
  // WorldChanges count from here.
  w.at_last_step = w.totals();
  w.last_changes = WorldChanges{};
}

void PhysicsWorld::remove_pull(PullId pull) { impl_->drop(impl_->live_pull(pull.value)); }

bool PhysicsWorld::has_pull(PullId pull) const {
  return pull.valid() && pull.value < static_cast<int>(impl_->pulls.size()) &&
         impl_->pulls[static_cast<std::size_t>(pull.value)].constraint != nullptr;
}

PullWrench PhysicsWorld::pull_wrench(PullId pull) const {
  const SlotPullConstraint& c = *impl_->live_pull(pull.value).constraint;
  PullWrench w{eig(c.applied_force_N()), eig(c.applied_torque_Nm())};
  for (int i = 0; i < 6; ++i) {
    w.row_load[static_cast<std::size_t>(i)] = c.applied_load(i);
    w.row_bound[static_cast<std::size_t>(i)] = c.row_bound(i);
  }
  return w;
}

BodyState PhysicsWorld::state(int body) const {
  const Impl::Body& b = impl_->live(body);
  const Impl::BaseCopy& mb = impl_->base_copies[static_cast<std::size_t>(body)];
  // The base is rigidly fixed to the body: frame B and the com follow from it. Quaternions
  // throughout (Bullet stores the world-to-base rotation): this runs for every body every step.
  const Eigen::Quaterniond q_WB = (eig(mb.world_to_base).conjugate() * b.q_base_B).normalized();
  const Eigen::Vector3d base_pos = eig(mb.position);
  BodyState s;
  s.q_WB = q_WB;
  s.com_W = b.base_offset_B.isZero() ? base_pos : Eigen::Vector3d(base_pos - q_WB * b.base_offset_B);
  s.omega_W = eig(mb.omega);
  s.velocity_W = eig(mb.velocity) + s.omega_W.cross(s.com_W - base_pos);
  return s;
}

void PhysicsWorld::apply(int body, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W) {
  const Impl::Body& b = impl_->live(body);
  Impl::BaseLoad& load = impl_->base_loads[static_cast<std::size_t>(body)];
  // At the body's com: for a base away from the com, the force's moment about the base moves too.
  load.force += bt(force_W);
  if (b.base_offset_B.isZero()) {  // collapsed: the base is at the com
    load.torque += bt(torque_W);
    return;
  }
  const btQuaternion& q = impl_->base_copies[static_cast<std::size_t>(body)].world_to_base;
  const Eigen::Vector3d arm = -(eig(q).inverse().toRotationMatrix() * b.base_axes_B.transpose()) * b.base_offset_B;  // base -> com, world
  load.torque += bt(Eigen::Vector3d(torque_W + arm.cross(force_W)));
}

void PhysicsWorld::apply_to_module(int body, int module, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W) {
  const Impl::Body& b = impl_->live(body);
  Impl::BaseLoad& load = impl_->base_loads[static_cast<std::size_t>(body)];
  if (!b.links) {
    const btQuaternion& q = impl_->base_copies[static_cast<std::size_t>(body)].world_to_base;
    const Eigen::Matrix3d R_WB = eig(q).inverse().toRotationMatrix() * b.base_axes_B.transpose();
    const Eigen::Vector3d arm = R_WB * b.module_com_B[module];  // com -> module com
    load.force += bt(force_W);
    load.torque += bt(Eigen::Vector3d(torque_W + arm.cross(force_W)));
    return;
  }
  const int link = b.link_of_module[module];
  btMultiBody& mb = *b.multibody;  // a link's loads go to Bullet at once (the links representation, a few bodies)
  if (link < 0) {
    load.force += bt(force_W);
    load.torque += bt(torque_W);
  } else {
    mb.addLinkForce(link, bt(force_W));
    mb.addLinkTorque(link, bt(torque_W));
  }
}


void PhysicsWorld::step_shard(int shard) {
  Impl& w = *impl_;
  Shard& s = *w.shards[static_cast<std::size_t>(shard)];
  // The loads gathered since the last step: added to forces Bullet cleared after it, so the
  // sums are the ones adding them one by one would make (0 + their sum, then gravity).
  for (const Shard::Member& m : s.members) {
    Impl::BaseLoad& load = w.base_loads[static_cast<std::size_t>(m.body)];
    m.multibody->addBaseForce(load.force);
    m.multibody->addBaseTorque(load.torque);
    load = Impl::BaseLoad{};
  }
  // Exactly one internal step per call: forces are cleared once per call, not per substep.
  s.world.stepSimulation(w.dt_s, 0, w.dt_s);
  w.find_ground_contacts(s);
  w.count_rows(s);
  for (const Shard::Member& m : s.members) w.copy_base(static_cast<std::size_t>(m.body), *m.multibody);
  if (w.shards.size() > 1) w.bound(s);
}

void PhysicsWorld::end_step() { impl_->note_changes(); }

const WorldChanges& PhysicsWorld::last_step_changes() const { return impl_->last_changes; }

// The manifolds as the solver saw them (none is refreshed after the solve): its contact rows
// and, for its Jacobians, those rows times the degrees of freedom of the two bodies.
void PhysicsWorld::Impl::count_rows(Shard& s) {
  s.rows = 0;
  s.dof_rows = 0;
  const auto dofs = [](const btCollisionObject* o) {
    const auto* c = btMultiBodyLinkCollider::upcast(o);
    return c ? c->m_multiBody->getNumDofs() + 6 : 0;
  };
  btDispatcher* d = s.world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    int n = 0;
    for (int c = 0; c < m->getNumContacts(); ++c)
      if (m->getContactPoint(c).getDistance() <= m->getContactProcessingThreshold()) ++n;
    s.rows += n;
    if (n > 0) s.dof_rows += static_cast<std::int64_t>(n) * (dofs(m->getBody0()) + dofs(m->getBody1()));
  }
}

// Where the shard's bodies are after its step: their spheres and the shard's bounds, for the
// proximity pass before the next one. Each shard writes its own bodies' entries only.
void PhysicsWorld::Impl::bound(Shard& s) {
  s.bounds.setEmpty();
  for (const Shard::Member& m : s.members) {
    spheres[static_cast<std::size_t>(m.body)].centre_W = eig(base_copies[static_cast<std::size_t>(m.body)].position);
    grow(s, m.body);
  }
}

void PhysicsWorld::Impl::note_changes() {
  std::int64_t rows = 0, dof_rows = 0;
  touching.clear();
  near.clear();
  for (const auto& s : shards) {  // in shard order: the sums never depend on which thread stepped which
    rows += s->rows;
    dof_rows += s->dof_rows;
    touching.insert(touching.end(), s->touching.begin(), s->touching.end());
    near.insert(near.end(), s->near.begin(), s->near.end());
  }
  // A pair has one manifold per pair of colliders (links, compound children): once each.
  for (auto* pairs : {&touching, &near}) {
    std::sort(pairs->begin(), pairs->end());
    pairs->erase(std::unique(pairs->begin(), pairs->end()), pairs->end());
  }
  const Totals now = totals();
  last_changes.manifolds_made_before = last_changes.manifolds_made;
  last_changes.bodies_or_pulls_added = static_cast<int>(now.added - at_last_step.added);
  last_changes.bodies_moved = static_cast<int>(now.moved - at_last_step.moved);
  last_changes.pairs_made = static_cast<int>(now.pairs_made - at_last_step.pairs_made);
  last_changes.pairs_dropped = static_cast<int>(now.pairs_dropped - at_last_step.pairs_dropped);
  last_changes.manifolds_made = static_cast<int>(now.manifolds_made - at_last_step.manifolds_made);
  last_changes.manifolds_dropped = static_cast<int>(now.manifolds_dropped - at_last_step.manifolds_dropped);
  last_changes.contact_peak = rows > peak_rows || dof_rows > peak_dof_rows;
  peak_rows = std::max(peak_rows, rows);
  peak_dof_rows = std::max(peak_dof_rows, dof_rows);
  at_last_step = now;
}

// One pass over the shard's manifolds: each body's ground contact and obstacle contact, and the
// pairs of bodies in contact.
void PhysicsWorld::Impl::find_ground_contacts(Shard& s) {
  for (const int b : s.grounded) {
    ground_contacts[static_cast<std::size_t>(b)] = GroundContact{};
    obstacle_contacts[static_cast<std::size_t>(b)] = ObstacleContact{};
  }
  s.grounded.clear();
  s.touching.clear();
  s.near.clear();
  btDispatcher* d = s.world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    if (m->getNumContacts() == 0) continue;
    const int i0 = body_of(m->getBody0()), i1 = body_of(m->getBody1());
    if (i0 >= 0 && i1 >= 0) {  // two bodies (never one body's own colliders: filtered)
      s.near.push_back(pair_key(i0, i1));
      for (int c = 0; c < m->getNumContacts(); ++c)
        if (m->getContactPoint(c).getDistance() <= 0.001) {
          s.touching.push_back(pair_key(i0, i1));  // within the capacity reserved, but in steps that make contacts
          break;
        }
      continue;
    }
    const bool fixed_first = i0 < 0;
    const int body = fixed_first ? i1 : i0, fixed = fixed_first ? i0 : i1;
    if (body < 0) continue;
    GroundContact& ground = ground_contacts[static_cast<std::size_t>(body)];
    ObstacleContact& obstacle = obstacle_contacts[static_cast<std::size_t>(body)];
    if (!ground.near() && !obstacle.near()) s.grounded.push_back(body);  // its first manifold in this pass: cleared before the next
    GroundContact& g = fixed == kGroundIndex ? ground : static_cast<GroundContact&>(obstacle);
    for (int c = 0; c < m->getNumContacts(); ++c) {
      const btManifoldPoint& p = m->getContactPoint(c);
      g.pushed = g.pushed || p.getAppliedImpulse() > 0.0;
      if (p.getDistance() <= 0.001) g.touching = true;
      if (p.getDistance() < g.distance_m) {
        g.distance_m = p.getDistance();
        g.point_W = eig(fixed_first ? p.getPositionWorldOnB() : p.getPositionWorldOnA());
        if (fixed != kGroundIndex) obstacle.obstacle = obstacle_of(fixed);
      }
    }
  }
}

ObstacleContact PhysicsWorld::obstacle_contact(int body) const {
  impl_->live(body);
  const auto i = static_cast<std::size_t>(body);
  return i < impl_->obstacle_contacts.size() ? impl_->obstacle_contacts[i] : ObstacleContact{};
}

const std::vector<std::uint64_t>& PhysicsWorld::touching_pairs() const { return impl_->touching; }
const std::vector<std::uint64_t>& PhysicsWorld::near_pairs() const { return impl_->near; }

GroundContact PhysicsWorld::ground_contact(int body) const {
  impl_->live(body);
  const auto i = static_cast<std::size_t>(body);
  return i < impl_->ground_contacts.size() ? impl_->ground_contacts[i] : GroundContact{};
}

BulletMassReadback PhysicsWorld::readback(int body) const {
  const Impl::Body& b = impl_->live(body);
  const btMultiBody& mb = *b.multibody;
  // Composite of what Bullet holds: base and links, each its mass, diagonal inertia and world pose.
  struct Piece {
    double mass;
    Eigen::Vector3d com_W;
    Eigen::Matrix3d inertia_W;
  };
  std::vector<Piece> pieces;
  const Eigen::Matrix3d R_W_base = eig(mb.getWorldToBaseRot()).inverse().toRotationMatrix();
  pieces.push_back({mb.getBaseMass(), eig(mb.getBasePos()),
                    R_W_base * eig(mb.getBaseInertia()).asDiagonal() * R_W_base.transpose()});
  for (int i = 0; i < mb.getNumLinks(); ++i) {
    const btMatrix3x3 frame = mb.localFrameToWorld(i, btMatrix3x3::getIdentity());
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = frame[r][c];
    const Eigen::Vector3d I = eig(mb.getLinkInertia(i));
    pieces.push_back({mb.getLinkMass(i), eig(mb.localPosToWorld(i, btVector3(0, 0, 0))), R * I.asDiagonal() * R.transpose()});
  }
  BulletMassReadback r;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& p : pieces) {
    r.mass_kg += p.mass;
    moment += p.mass * p.com_W;
  }
  r.com_W = moment / r.mass_kg;
  for (const auto& p : pieces) {
    const Eigen::Vector3d d = p.com_W - r.com_W;
    r.inertia_W_kgm2 += p.inertia_W + p.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  r.links = mb.getNumLinks();
  r.collider_children = b.links ? static_cast<int>(b.link_shapes.size()) : b.compound->getNumChildShapes();
  return r;
}

PhysicsWorld::ModuleReadback PhysicsWorld::module_readback(int body, int module) const {
  const Impl::Body& b = impl_->live(body);
  if (!b.links) throw std::invalid_argument("module_readback: the body is not in the links representation");
  const btMultiBody& mb = *b.multibody;
  const int link = b.link_of_module.at(static_cast<std::size_t>(module));
  if (link < 0) return {mb.getBaseMass(), eig(mb.getBasePos())};
  return {mb.getLinkMass(link), eig(mb.localPosToWorld(link, btVector3(0, 0, 0)))};
}

namespace {
// One pass of Bullet's collision detection in every shard (no step): f(i0, i1, deepest) for each
// manifold with points, i0 and i1 its colliders' user indices (body_of), deepest its largest
// penetration of the margin-grown colliders.
template <class F>
void each_penetration(const std::vector<std::unique_ptr<Shard>>& shards, F&& f) {
  for (const auto& shard : shards) {
    btMultiBodyDynamicsWorld& world = shard->world;
    world.performDiscreteCollisionDetection();
    btDispatcher* d = world.getDispatcher();
    for (int i = 0; i < d->getNumManifolds(); ++i) {
      const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
      if (m->getNumContacts() == 0) continue;
      double deepest = -1e300;
      for (int c = 0; c < m->getNumContacts(); ++c) deepest = std::max(deepest, -m->getContactPoint(c).getDistance());
      f(body_of(m->getBody0()), body_of(m->getBody1()), deepest);
    }
  }
}

// The deepest per key: `out` keeps one entry per (first, second) pair of keys.
template <class P, class Key>
void keep_deepest(std::vector<P>& out, const P& p, Key key) {
  const auto it = std::find_if(out.begin(), out.end(), [&](const P& q) { return key(q) == key(p); });
  if (it == out.end()) out.push_back(p);
  else it->depth_m = std::max(it->depth_m, p.depth_m);
}
}  // namespace

std::vector<BodyPenetration> PhysicsWorld::body_penetrations() {
  // Bodies that may touch share a shard first: each shard's collision detection then finds
  // every pair there is.
  impl_->keep_touching_bodies_together();
  // A manifold's distance is between the margin-grown colliders (each hull grown by its margin):
  // the tetrahedra themselves are that much less deep in each other.
  std::vector<BodyPenetration> out;
  const auto key = [](const BodyPenetration& p) { return std::pair(p.body_a, p.body_b); };
  each_penetration(impl_->shards, [&](int a, int b, double deepest) {
    if (a < 0 || b < 0 || a == b) return;
    keep_deepest(out, BodyPenetration{std::min(a, b), std::max(a, b), deepest - 2 * kModuleColliderMargin_m}, key);
  });
  std::sort(out.begin(), out.end(), [&](const BodyPenetration& x, const BodyPenetration& y) { return key(x) < key(y); });
  return out;
}

std::vector<ObstaclePenetration> PhysicsWorld::obstacle_penetrations() {
  std::vector<ObstaclePenetration> out;
  if (impl_->obstacle_shapes.empty()) return out;
  const auto key = [](const ObstaclePenetration& p) { return std::pair(p.body, p.obstacle); };
  each_penetration(impl_->shards, [&](int i0, int i1, double deepest) {
    const int body = std::max(i0, i1), fixed = std::min(i0, i1);
    if (body < 0 || fixed >= kGroundIndex) return;
    // The obstacle's margin is inside its extents: only the module's grows its collider.
    keep_deepest(out, ObstaclePenetration{body, obstacle_of(fixed), deepest - kModuleColliderMargin_m}, key);
  });
  std::sort(out.begin(), out.end(), [&](const ObstaclePenetration& x, const ObstaclePenetration& y) { return key(x) < key(y); });
  return out;
}

}  // namespace ftasim::engine
