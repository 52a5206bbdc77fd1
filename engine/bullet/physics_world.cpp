// PhysicsWorld: Bullet's btMultiBodyDynamicsWorld set up for flight (no damping, no sleeping, finite ground).
#include "engine/bullet/physics_world.h"
#include "assembly/gravity.h"

#include <algorithm>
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
#include "engine/bullet/slot_pull_constraint.h"
#include "engine/demand.h"
#include "engine/state_hash.h"

namespace ftasim::engine {

namespace {
constexpr int kGroundGroup = 1;
constexpr int kBodyGroup = 2;
constexpr int kPullSweepsPerIteration = 5;
}  // namespace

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

// Every body collider carries its body's index as Bullet's user index; the ground has -1.
int body_of(const btCollisionObject* o) { return o->getUserIndex(); }
int body_of(const btBroadphaseProxy* p) { return body_of(static_cast<const btCollisionObject*>(p->m_clientObject)); }

std::uint64_t pair_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

// Links of one multibody never collide with each other: filtered before the broadphase pairs
// them (PITFALLS.md: at 1024 links the pairs alone cost more than the dynamics). Pairs of
// bodies whose collisions are switched off (docking partners) are filtered here too: Bullet's
// per-object ignore list has no effect between two multibodies' link colliders (PITFALLS.md).
struct BodyPairFilter : btOverlapFilterCallback {
  std::unordered_set<std::uint64_t> disabled;  // pair_key of body indices
  bool needBroadphaseCollision(btBroadphaseProxy* a, btBroadphaseProxy* b) const override {
    if (!(a->m_collisionFilterGroup & b->m_collisionFilterMask) || !(b->m_collisionFilterGroup & a->m_collisionFilterMask))
      return false;
    const auto* oa = static_cast<btCollisionObject*>(a->m_clientObject);
    const auto* ob = static_cast<btCollisionObject*>(b->m_clientObject);
    const auto* ca = btMultiBodyLinkCollider::upcast(oa);
    const auto* cb = btMultiBodyLinkCollider::upcast(ob);
    if (ca && cb && ca->m_multiBody == cb->m_multiBody) return false;
    if (disabled.empty()) return true;
    const int ia = body_of(oa), ib = body_of(ob);
    return ia < 0 || ib < 0 || !disabled.contains(pair_key(ia, ib));
  }
};

// Drops the broadphase pairs (and with them the contact manifolds) between two bodies.
struct DropPairs : btOverlapCallback {
  int a, b;
  DropPairs(int a_, int b_) : a(a_), b(b_) {}
  bool processOverlap(btBroadphasePair& pair) override {
    const int i0 = body_of(pair.m_pProxy0), i1 = body_of(pair.m_pProxy1);
    return (i0 == a && i1 == b) || (i0 == b && i1 == a);
  }
};

// Counts the broadphase pairs made and dropped (Bullet's ghost-pair hook: told of every pair the
// cache adds or removes, it changes nothing), for WorldChanges.
struct PairCounter : btOverlappingPairCallback {
  std::int64_t made = 0, dropped = 0;
  btBroadphasePair* addOverlappingPair(btBroadphaseProxy*, btBroadphaseProxy*) override {
    ++made;
    return nullptr;
  }
  void* removeOverlappingPair(btBroadphaseProxy*, btBroadphaseProxy*, btDispatcher*) override {
    ++dropped;
    return nullptr;
  }
  void removeOverlappingPairsContainingProxy(btBroadphaseProxy*, btDispatcher*) override {}
};

// A collider's place in the world's state: its body (-1: the ground) and its link (-1: the base).
struct ColliderKey {
  int body = -1, link = -1;
  auto operator<=>(const ColliderKey&) const = default;
};
ColliderKey collider_key(const btCollisionObject* o) {
  const auto* c = btMultiBodyLinkCollider::upcast(o);
  return {body_of(o), c ? c->m_link : -1};
}

// Where a manifold stands in the solver's order: manifolds with contact points first, by their
// two colliders (the lower key first) and the compound children the points are on (one
// manifold per child pair), then those without points (which give the solver nothing).
struct ManifoldKey {
  int empty = 0;
  ColliderKey a, b;
  int part_a = 0, index_a = 0, part_b = 0, index_b = 0;
  auto operator<=>(const ManifoldKey&) const = default;
};
// The lower collider first, with its points' part and child index.
ManifoldKey ordered(ManifoldKey k) {
  if (k.b < k.a) {
    std::swap(k.a, k.b);
    std::swap(k.part_a, k.part_b);
    std::swap(k.index_a, k.index_b);
  }
  return k;
}
ManifoldKey manifold_key(const btPersistentManifold* m) {
  ManifoldKey k;
  k.empty = m->getNumContacts() == 0 ? 1 : 0;
  k.a = collider_key(m->getBody0());
  k.b = collider_key(m->getBody1());
  if (!k.empty) {
    const btManifoldPoint& p = m->getContactPoint(0);
    k.part_a = p.m_partId0;
    k.index_a = p.m_index0;
    k.part_b = p.m_partId1;
    k.index_b = p.m_index1;
  }
  return ordered(k);
}

// Bullet's dispatcher, counting the contact manifolds it makes and releases (for WorldChanges),
// and putting them in their canonical order (ManifoldKey) for the solver. Bullet solves
// contacts in the order of its manifold array, which is the history of the pairs' creation and
// release (a release moves the last manifold into the freed place); sorted by what they join,
// the solver's input depends on the state alone, so that a world rebuilt from a saved state
// solves as the one that was saved.
struct CountingDispatcher : btCollisionDispatcher {
  using btCollisionDispatcher::btCollisionDispatcher;
  std::int64_t made = 0, released = 0;
  btPersistentManifold* getNewManifold(const btCollisionObject* b0, const btCollisionObject* b1) override {
    ++made;
    return btCollisionDispatcher::getNewManifold(b0, b1);
  }
  void releaseManifold(btPersistentManifold* manifold) override {
    ++released;
    btCollisionDispatcher::releaseManifold(manifold);
  }
  void sort_canonical() {
    const int n = m_manifoldsPtr.size();
    if (n == 0) return;
    btPersistentManifold** m = &m_manifoldsPtr[0];
    // Keys are unique among manifolds with points; std::sort allocates nothing (stable_sort would).
    std::sort(m, m + n, [](const btPersistentManifold* x, const btPersistentManifold* y) {
      return manifold_key(x) < manifold_key(y);
    });
    for (int i = 0; i < n; ++i) m[i]->m_index1a = i;  // where releaseManifold looks for it
  }
};

// Bullet's multibody world with a solver input that depends on the state alone (see
// CountingDispatcher): the manifolds sorted after collision detection and handed to the solver
// in that order, as one island. Bullet's own island processing numbers islands by a union-find
// over the broadphase pairs, whose boxes carry history (each is fattened, and moved only when
// its collider leaves it), then quick-sorts the manifolds by island number, which permutes
// those of one island depending on how many others there are (zero-point manifolds included).
// Here every body is in one island (calculateSimulationIslands), so the pulls, sorted by island,
// keep a fixed permutation of the order they were added, and solveConstraints passes the
// manifolds as sorted. (Not splitting islands would do it too, but Bullet 3.24's unsplit path
// hands the solver m_numConstraints, the rigid constraints' count, as the number of multibody
// constraints: no pull would act.) Solved together, bodies that share no contact or pull do
// not change each other's solution: the solver sweeps all rows until none changes, and the
// rows of a part that no longer changes stay as they are while the others iterate.
struct CanonicalWorld : btMultiBodyDynamicsWorld {
  CountingDispatcher& dispatch;
  btAlignedObjectArray<btCollisionObject*> island_bodies;
  btAlignedObjectArray<btPersistentManifold*> island_manifolds;
  int island = -1;  // the island tag every body has (-1: no body)
  CanonicalWorld(CountingDispatcher* d, btBroadphaseInterface* b, btMultiBodyConstraintSolver* s, btCollisionConfiguration* c)
      : btMultiBodyDynamicsWorld(d, b, s, c), dispatch(*d) {}
  void performDiscreteCollisionDetection() override {
    btMultiBodyDynamicsWorld::performDiscreteCollisionDetection();
    dispatch.sort_canonical();
  }
  void calculateSimulationIslands() override {
    btSimulationIslandManager& islands = *getSimulationIslandManager();
    islands.updateActivationState(this, &dispatch);
    int first = -1;
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      const btCollisionObject* o = m_collisionObjects[i];
      if (o->isStaticOrKinematicObject()) continue;
      if (first < 0) first = o->getIslandTag();
      else islands.getUnionFind().unite(first, o->getIslandTag());
    }
    islands.storeIslandActivationState(this);
  }
  void solveConstraints(btContactSolverInfo& info) override {
    solveExternalForces(info);
    // Bullet's bookkeeping of the islands (activation), then the one island as sorted.
    m_islandManager->buildIslands(&dispatch, this);
    island_bodies.resize(0);
    island = -1;
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      btCollisionObject* o = m_collisionObjects[i];
      if (o->isStaticOrKinematicObject()) continue;
      island = o->getIslandTag();
      island_bodies.push_back(o);
    }
    island_manifolds.resize(0);
    for (int i = 0; i < dispatch.getNumManifolds(); ++i) {
      btPersistentManifold* m = dispatch.getManifoldByIndexInternal(i);
      if (dispatch.needsResponse(m->getBody0(), m->getBody1())) island_manifolds.push_back(m);
    }
    if (island >= 0)
      m_solverMultiBodyIslandCallback->processIsland(&island_bodies[0], island_bodies.size(),
                                                     island_manifolds.size() ? &island_manifolds[0] : nullptr,
                                                     island_manifolds.size(), island);
    solveInternalConstraints(info);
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

struct PhysicsWorld::Impl {
  double dt_s;
  btDefaultCollisionConfiguration config;
  CountingDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  CanonicalWorld world{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btBoxShape> ground_shape;
  std::unique_ptr<btRigidBody> ground;
  std::unique_ptr<btDefaultMotionState> ground_motion;
  struct Body {
    std::unique_ptr<btMultiBody> multibody;
    std::unique_ptr<btMultiBodyLinkCollider> collider;  // the base's
    std::vector<std::unique_ptr<btMultiBodyLinkCollider>> link_colliders;
    std::unique_ptr<btCompoundShape> compound;                  // collapsed: every module
    std::vector<std::unique_ptr<btCompoundShape>> link_shapes;  // links: one module each
    std::unique_ptr<btConvexHullShape> module_shape;
    // Bullet's base frame relative to frame B: rotation R_B,base and the base's com relative to
    // the body's com. For the collapsed body the base is P at the com.
    Eigen::Matrix3d base_axes_B;
    Eigen::Quaterniond q_base_B;  // the same rotation from B to the base, as a quaternion (R_base,B)
    Eigen::Vector3d base_offset_B = Eigen::Vector3d::Zero();
    bool links = false;
    std::vector<int> link_of_module;  // -1: the base
    std::vector<Eigen::Vector3d> module_com_B;  // each module's com relative to the body com
  };
  std::vector<Body> bodies;  // by index; a removed body keeps its slot with no multibody
  // By body index, from one pass over the manifolds after each step (a pass per body would cost
  // bodies x manifolds per step with many modules resting on the ground); `grounded` lists the
  // entries set, to clear them before the next pass.
  std::vector<GroundContact> ground_contacts;
  std::vector<int> grounded;
  void find_ground_contacts();
  struct Pull {
    std::unique_ptr<SlotPullConstraint> constraint;  // null once removed
    int arriving = -1, receiving = -1;
  };
  std::vector<Pull> pulls;  // by handle, like bodies
  BodyPairFilter filter;
  // WorldChanges: the counts at the end of the last step, the peaks of the contact rows so far.
  PairCounter pair_counter;
  std::int64_t added = 0;  // bodies and pulls
  struct Totals {
    std::int64_t added = 0, pairs_made = 0, pairs_dropped = 0, manifolds_made = 0, manifolds_dropped = 0;
  } at_last_step;
  std::int64_t peak_rows = 0, peak_dof_rows = 0;
  WorldChanges last_changes;
  void note_changes();

  explicit Impl(double dt) : dt_s(dt) {}
  ~Impl() {
    for (std::size_t i = 0; i < bodies.size(); ++i)
      if (bodies[i].multibody) remove(static_cast<int>(i));
    if (ground) world.removeRigidBody(ground.get());
    world.getPairCache()->setInternalGhostPairCallback(nullptr);  // pair_counter goes before the world
  }
  Body& live(int body) {
    FTASIM_DEMAND(body >= 0 && body < static_cast<int>(bodies.size()) && bodies[static_cast<std::size_t>(body)].multibody,
                  "a world body index names a body in the world (not removed: indices are never reused)");
    return bodies[static_cast<std::size_t>(body)];
  }
  const Body& live(int body) const { return const_cast<Impl*>(this)->live(body); }
  // Every collider of a body: the base's and the links'.
  std::vector<btMultiBodyLinkCollider*> colliders(int body) const {
    const Body& b = live(body);
    std::vector<btMultiBodyLinkCollider*> out;
    if (b.collider) out.push_back(b.collider.get());
    for (const auto& c : b.link_colliders) out.push_back(c.get());
    return out;
  }
  Pull& live_pull(int pull) {
    FTASIM_DEMAND(pull >= 0 && pull < static_cast<int>(pulls.size()) && pulls[static_cast<std::size_t>(pull)].constraint,
                  "a PullId names a pull in the world (not removed: ids are never reused)");
    return pulls[static_cast<std::size_t>(pull)];
  }
  void drop(Pull& p) {
    world.removeMultiBodyConstraint(p.constraint.get());
    p.constraint.reset();
  }
  void remove(int body) {
    Body& b = live(body);
    btMultiBody* mb = b.multibody.get();
    // Its pulls first: they point at the multibody.
    for (Pull& p : pulls)
      if (p.constraint && (p.arriving == body || p.receiving == body)) drop(p);
    for (int i = world.getNumMultiBodyConstraints() - 1; i >= 0; --i) {
      btMultiBodyConstraint* c = world.getMultiBodyConstraint(i);
      if (c->getMultiBodyA() == mb || c->getMultiBodyB() == mb) world.removeMultiBodyConstraint(c);
    }
    // removeCollisionObject also drops the collider's broadphase pairs and contact manifolds.
    for (btMultiBodyLinkCollider* c : colliders(body)) world.removeCollisionObject(c);
    world.removeMultiBody(mb);
    // Colliders before the multibody and the shapes they point at.
    b.collider.reset();
    b.link_colliders.clear();
    b.multibody.reset();
    b.link_shapes.clear();
    b.compound.reset();
    b.module_shape.reset();
  }
};

PhysicsWorld::PhysicsWorld(double dt_s, const GroundDef& ground) : impl_(std::make_unique<Impl>(dt_s)) {
  auto& w = impl_->world;
  w.setGravity(btVector3(0, 0, -assembly::kGravity_m_s2));
  // Keep the solver's order fixed: determinism across runs (PITFALLS.md).
  w.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  // The pulls (SlotPullConstraint, the only non-contact constraints) are six coupled rows: a
  // force at the arriving com turns the receiving body, which the angular rows feel. Bullet's
  // 10 Gauss-Seidel sweeps leave a few per cent of each step's target unmet, which softens the
  // law (a 1 mm gap closed 1.5 % of it off the law); 5 inner sweeps per sweep meet it to 1e-5
  // (tests/engine/bullet/slot_pull_constraint_test.cpp). Contacts keep Bullet's own iterations.
  w.getSolverInfo().m_numNonContactInnerIterations = kPullSweepsPerIteration;
  w.getPairCache()->setOverlapFilterCallback(&impl_->filter);
  w.getPairCache()->setInternalGhostPairCallback(&impl_->pair_counter);
  impl_->ground_shape = std::make_unique<btBoxShape>(btVector3(ground.half_extent_m, ground.half_extent_m, 0.5));
  btTransform at;
  at.setIdentity();
  at.setOrigin(btVector3(0, 0, -0.5));  // top face at z = 0
  impl_->ground_motion = std::make_unique<btDefaultMotionState>(at);
  btRigidBody::btRigidBodyConstructionInfo info(0.0, impl_->ground_motion.get(), impl_->ground_shape.get());
  info.m_friction = ground.friction;
  impl_->ground = std::make_unique<btRigidBody>(info);
  impl_->ground->setUserIndex(-1);  // not a body (BodyPairFilter, touches)
  w.addRigidBody(impl_->ground.get(), kGroundGroup, kBodyGroup);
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
    impl_->world.addCollisionObject(c.get(), kBodyGroup, kGroundGroup | kBodyGroup);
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
  impl_->world.addMultiBody(&mb);
  impl_->bodies.push_back(std::move(b));
  // Sized here, not in step(): find_ground_contacts then allocates nothing (a body is listed
  // in `grounded` at most once).
  impl_->ground_contacts.resize(impl_->bodies.size());
  impl_->grounded.reserve(impl_->bodies.size());
  ++impl_->added;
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
  auto& world = impl_->world;
  btOverlappingPairCache* cache = world.getPairCache();
  const std::uint64_t key = pair_key(body_a, body_b);
  if (!collide) {
    if (!impl_->filter.disabled.insert(key).second) return;
    // The filter only sees new pairs: the ones the broadphase holds already go now.
    DropPairs drop(body_a, body_b);
    cache->processAllOverlappingPairs(&drop, world.getDispatcher());
    return;
  }
  if (impl_->filter.disabled.erase(key) == 0) return;
  // The broadphase looks for new pairs only where a proxy's (fattened) box moves, so pairs that
  // overlap already would be missed until then: query every leaf box of one body against the
  // tree, as the broadphase itself would, and add the pairs with the other.
  const std::vector<btMultiBodyLinkCollider*> mine = impl_->colliders(body_a);
  for (btMultiBodyLinkCollider* c : mine) {
    btBroadphaseProxy* proxy = c->getBroadphaseHandle();
    const btDbvtVolume& box = static_cast<btDbvtProxy*>(proxy)->leaf->volume;
    ProxiesOfBody query(body_b);
    impl_->broadphase.aabbTest(box.Mins(), box.Maxs(), query);
    for (btBroadphaseProxy* other : query.found) cache->addOverlappingPair(proxy, other);
  }
}

bool PhysicsWorld::touches(int body_a, int body_b) const {
  impl_->live(body_a);
  impl_->live(body_b);
  btDispatcher* d = impl_->world.getDispatcher();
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
  for (const auto& b : impl_->bodies) c.bodies_live += b.multibody ? 1 : 0;
  c.collision_objects = impl_->world.getNumCollisionObjects();
  c.overlapping_pairs = impl_->world.getPairCache()->getNumOverlappingPairs();
  c.multibody_constraints = impl_->world.getNumMultiBodyConstraints();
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
  const Impl::Body& a = impl_->live(arriving);
  const Impl::Body& r = impl_->live(receiving);
  if (handle < 0 || (handle < static_cast<int>(impl_->pulls.size()) && impl_->pulls[static_cast<std::size_t>(handle)].constraint))
    throw StateFileError("damaged: a pull handle is given twice");
  // Bullet's base frame of each body: R_W,base = R_WB base_axes_B, the base at the com plus
  // base_offset_B. The arriving com and its slot point, and frame B, in those base frames.
  const Eigen::Vector3d pivot_in_A = a.base_axes_B.transpose() * -a.base_offset_B;
  const Eigen::Vector3d pivot_in_B = r.base_axes_B.transpose() * (pull.slot_com_B - r.base_offset_B);
  if (handle >= static_cast<int>(impl_->pulls.size())) impl_->pulls.resize(static_cast<std::size_t>(handle) + 1);
  Impl::Pull& p = impl_->pulls[static_cast<std::size_t>(handle)];
  p.constraint = std::make_unique<SlotPullConstraint>(a.multibody.get(), r.multibody.get(), bt(pivot_in_A),
                                                      bt(pivot_in_B), bt(a.q_base_B), bt(r.q_base_B), pull.law);
  p.arriving = arriving;
  p.receiving = receiving;
  impl_->world.addMultiBodyConstraint(p.constraint.get());
  ++impl_->added;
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
  for (const Impl::Body& b : w.bodies) {
    if (!b.multibody) continue;
    const btMultiBody& mb = *b.multibody;
    const btQuaternion q = mb.getWorldToBaseRot();
    s.bases.push_back({eig3(mb.getBasePos()), Eigen::Vector4d(q.x(), q.y(), q.z(), q.w()), eig3(mb.getBaseVel()),
                       eig3(mb.getBaseOmega())});
  }
  const btDispatcher* d = w.world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = const_cast<btDispatcher*>(d)->getManifoldByIndexInternal(i);
    if (m->getNumContacts() == 0) continue;
    const ColliderKey a = collider_key(m->getBody0()), b = collider_key(m->getBody1());
    WorldState::Manifold out{a.body, a.link, b.body, b.link, {}};
    for (int c = 0; c < m->getNumContacts(); ++c) out.points.push_back(point_state(m->getContactPoint(c)));
    s.manifolds.push_back(std::move(out));
  }
  std::vector<int> grounded = w.grounded;
  std::sort(grounded.begin(), grounded.end());
  for (const int b : grounded) {
    const GroundContact& g = w.ground_contacts[static_cast<std::size_t>(b)];
    s.grounds.push_back({b, g.touching, g.pushed, g.distance_m, g.point_W});
  }
  for (int i = 0; i < w.world.getNumMultiBodyConstraints(); ++i) {
    const btMultiBodyConstraint* c = w.world.getMultiBodyConstraint(i);
    for (std::size_t h = 0; h < w.pulls.size(); ++h)
      if (w.pulls[h].constraint.get() == c) s.pull_order.push_back(static_cast<int>(h));
  }
  s.disabled_pairs.assign(w.filter.disabled.begin(), w.filter.disabled.end());
  std::sort(s.disabled_pairs.begin(), s.disabled_pairs.end());
  return s;
}

void PhysicsWorld::restore_state(const WorldState& s) {
  Impl& w = *impl_;
  if (static_cast<int>(w.bodies.size()) > s.bodies_added || static_cast<int>(w.pulls.size()) > s.pulls_added)
    throw StateFileError("damaged: more bodies or pulls than the state counts");
  w.bodies.resize(static_cast<std::size_t>(s.bodies_added));  // the rest: removed before the state was saved
  w.pulls.resize(static_cast<std::size_t>(s.pulls_added));
  w.ground_contacts.assign(w.bodies.size(), GroundContact{});
  w.grounded.clear();
  w.grounded.reserve(w.bodies.size());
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
  // The pulls as the solver takes them (restore_pull was called in this order).
  if (w.world.getNumMultiBodyConstraints() != static_cast<int>(s.pull_order.size()))
    throw StateFileError("damaged: the pulls do not match the pull order");
  for (int i = 0; i < w.world.getNumMultiBodyConstraints(); ++i) {
    const int h = s.pull_order[static_cast<std::size_t>(i)];
    if (h < 0 || h >= static_cast<int>(w.pulls.size()) || w.pulls[static_cast<std::size_t>(h)].constraint.get() != w.world.getMultiBodyConstraint(i))
      throw StateFileError("damaged: the pulls do not match the pull order");
  }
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
  w.world.performDiscreteCollisionDetection();
  CountingDispatcher& d = w.dispatcher;
  std::vector<std::pair<ManifoldKey, btPersistentManifold*>> found;
  for (int i = 0; i < d.getNumManifolds(); ++i) {
    btPersistentManifold* m = d.getManifoldByIndexInternal(i);
    if (m->getNumContacts() > 0) found.emplace_back(manifold_key(m), m);
    m->clearManifold();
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
  d.sort_canonical();
  for (const WorldState::Ground& g : s.grounds) {
    if (g.body < 0 || g.body >= static_cast<int>(w.bodies.size())) throw StateFileError("damaged: a ground contact names no body");
    w.ground_contacts[static_cast<std::size_t>(g.body)] = GroundContact{g.touching, g.distance_m, g.pushed, g.point_W};
    w.grounded.push_back(g.body);
  }
  // WorldChanges count from here.
  w.at_last_step = {w.added, w.pair_counter.made, w.pair_counter.dropped, w.dispatcher.made, w.dispatcher.released};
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
  const btMultiBody& mb = *b.multibody;
  // The base is rigidly fixed to the body: frame B and the com follow from it. Quaternions
  // throughout (Bullet stores the world-to-base rotation): this runs for every body every step.
  const Eigen::Quaterniond q_WB = (eig(mb.getWorldToBaseRot()).conjugate() * b.q_base_B).normalized();
  const Eigen::Vector3d base_pos = eig(mb.getBasePos());
  BodyState s;
  s.q_WB = q_WB;
  s.com_W = b.base_offset_B.isZero() ? base_pos : Eigen::Vector3d(base_pos - q_WB * b.base_offset_B);
  s.omega_W = eig(mb.getBaseOmega());
  s.velocity_W = eig(mb.getBaseVel()) + s.omega_W.cross(s.com_W - base_pos);
  return s;
}

void PhysicsWorld::apply(int body, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W) {
  const Impl::Body& b = impl_->live(body);
  btMultiBody& mb = *b.multibody;
  // At the body's com: for a base away from the com, the force's moment about the base moves too.
  mb.addBaseForce(bt(force_W));
  if (b.base_offset_B.isZero()) {  // collapsed: the base is at the com
    mb.addBaseTorque(bt(torque_W));
    return;
  }
  const Eigen::Vector3d arm = -(eig(mb.getWorldToBaseRot()).inverse().toRotationMatrix() * b.base_axes_B.transpose()) *
                              b.base_offset_B;  // base -> com, world
  mb.addBaseTorque(bt(Eigen::Vector3d(torque_W + arm.cross(force_W))));
}

void PhysicsWorld::apply_to_module(int body, int module, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W) {
  const Impl::Body& b = impl_->live(body);
  btMultiBody& mb = *b.multibody;
  if (!b.links) {
    const Eigen::Matrix3d R_WB = eig(mb.getWorldToBaseRot()).inverse().toRotationMatrix() * b.base_axes_B.transpose();
    const Eigen::Vector3d arm = R_WB * b.module_com_B[module];  // com -> module com
    mb.addBaseForce(bt(force_W));
    mb.addBaseTorque(bt(Eigen::Vector3d(torque_W + arm.cross(force_W))));
    return;
  }
  const int link = b.link_of_module[module];
  if (link < 0) {
    mb.addBaseForce(bt(force_W));
    mb.addBaseTorque(bt(torque_W));
  } else {
    mb.addLinkForce(link, bt(force_W));
    mb.addLinkTorque(link, bt(torque_W));
  }
}

void PhysicsWorld::step() {
  // Exactly one internal step per call: forces are cleared once per call, not per substep.
  impl_->world.stepSimulation(impl_->dt_s, 0, impl_->dt_s);
  impl_->find_ground_contacts();
  impl_->note_changes();
}

const WorldChanges& PhysicsWorld::last_step_changes() const { return impl_->last_changes; }

void PhysicsWorld::Impl::note_changes() {
  // The manifolds as the solver saw them (none is refreshed after the solve): its contact rows
  // and, for its Jacobians, those rows times the degrees of freedom of the two bodies.
  std::int64_t rows = 0, dof_rows = 0;
  const auto dofs = [](const btCollisionObject* o) {
    const auto* c = btMultiBodyLinkCollider::upcast(o);
    return c ? c->m_multiBody->getNumDofs() + 6 : 0;
  };
  btDispatcher* d = world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    int n = 0;
    for (int c = 0; c < m->getNumContacts(); ++c)
      if (m->getContactPoint(c).getDistance() <= m->getContactProcessingThreshold()) ++n;
    rows += n;
    if (n > 0) dof_rows += static_cast<std::int64_t>(n) * (dofs(m->getBody0()) + dofs(m->getBody1()));
  }
  const Totals now{added, pair_counter.made, pair_counter.dropped, dispatcher.made, dispatcher.released};
  last_changes.manifolds_made_before = last_changes.manifolds_made;
  last_changes.bodies_or_pulls_added = static_cast<int>(now.added - at_last_step.added);
  last_changes.pairs_made = static_cast<int>(now.pairs_made - at_last_step.pairs_made);
  last_changes.pairs_dropped = static_cast<int>(now.pairs_dropped - at_last_step.pairs_dropped);
  last_changes.manifolds_made = static_cast<int>(now.manifolds_made - at_last_step.manifolds_made);
  last_changes.manifolds_dropped = static_cast<int>(now.manifolds_dropped - at_last_step.manifolds_dropped);
  last_changes.contact_peak = rows > peak_rows || dof_rows > peak_dof_rows;
  peak_rows = std::max(peak_rows, rows);
  peak_dof_rows = std::max(peak_dof_rows, dof_rows);
  at_last_step = now;
}

void PhysicsWorld::Impl::find_ground_contacts() {
  for (const int b : grounded) ground_contacts[static_cast<std::size_t>(b)] = GroundContact{};
  grounded.clear();
  btDispatcher* d = world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    const bool ground_first = m->getBody0() == ground.get();
    if (!ground_first && m->getBody1() != ground.get()) continue;
    const int body = body_of(ground_first ? m->getBody1() : m->getBody0());
    if (body < 0 || m->getNumContacts() == 0) continue;
    GroundContact& g = ground_contacts[static_cast<std::size_t>(body)];
    if (!g.near()) grounded.push_back(body);  // its first manifold in this pass: cleared before the next
    for (int c = 0; c < m->getNumContacts(); ++c) {
      const btManifoldPoint& p = m->getContactPoint(c);
      g.pushed = g.pushed || p.getAppliedImpulse() > 0.0;
      if (p.getDistance() <= 0.001) g.touching = true;
      if (p.getDistance() < g.distance_m) {
        g.distance_m = p.getDistance();
        g.point_W = eig(ground_first ? p.getPositionWorldOnB() : p.getPositionWorldOnA());
      }
    }
  }
}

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

std::vector<BodyPenetration> PhysicsWorld::body_penetrations() {
  btMultiBodyDynamicsWorld& world = impl_->world;
  world.performDiscreteCollisionDetection();
  // A manifold's distance is between the margin-grown colliders (each hull grown by its margin):
  // the tetrahedra themselves are that much less deep in each other.
  std::vector<BodyPenetration> out;
  btDispatcher* d = world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) {
    const btPersistentManifold* m = d->getManifoldByIndexInternal(i);
    int a = body_of(m->getBody0()), b = body_of(m->getBody1());
    if (a < 0 || b < 0 || a == b || m->getNumContacts() == 0) continue;
    if (a > b) std::swap(a, b);
    double deepest = -1e300;
    for (int c = 0; c < m->getNumContacts(); ++c) deepest = std::max(deepest, -m->getContactPoint(c).getDistance());
    const double depth = deepest - 2 * kModuleColliderMargin_m;
    const auto it = std::find_if(out.begin(), out.end(), [&](const BodyPenetration& p) { return p.body_a == a && p.body_b == b; });
    if (it == out.end()) out.push_back({a, b, depth});
    else it->depth_m = std::max(it->depth_m, depth);
  }
  std::sort(out.begin(), out.end(), [](const BodyPenetration& x, const BodyPenetration& y) {
    return std::pair(x.body_a, x.body_b) < std::pair(y.body_a, y.body_b);
  });
  return out;
}

}  // namespace ftasim::engine
