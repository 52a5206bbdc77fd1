// PhysicsWorld's shards: the split by place, the proximity pass before each step and the moves that keep bodies that may touch in one Bullet world.
#include "engine/bullet/physics_world_impl.h"

namespace ftasim::engine {

using namespace world_parts;

// The bodies that may touch `seed` (BodySphere), directly or through others, and the bodies
// pulled with any of them, all go into the shard that holds most of them (of those, the lowest):
// each body in index order, each pull that changes world in handle order. The group is closed
// under both relations, so no pair that may touch is left across shards, and what ends where
// depends on the bodies' places, shards and pulls alone, never on the order groups are found in.
void PhysicsWorld::Impl::unite(int seed) {
  ++stamp_now;
  component.clear();
  component.push_back(seed);
  stamp[static_cast<std::size_t>(seed)] = stamp_now;
  const auto reach = [&](int other) {
    if (stamp[static_cast<std::size_t>(other)] == stamp_now) return;
    stamp[static_cast<std::size_t>(other)] = stamp_now;
    component.push_back(other);
  };
  for (std::size_t k = 0; k < component.size(); ++k) {
    const int b = component[k];
    const BodySphere& s = spheres[static_cast<std::size_t>(b)];
    for (std::size_t o = 0; o < spheres.size(); ++o)
      if (static_cast<int>(o) != b && may_touch(s, spheres[o])) reach(static_cast<int>(o));
    for (const Pull& p : pulls)
      if (p.constraint && (p.arriving == b || p.receiving == b)) reach(p.arriving == b ? p.receiving : p.arriving);
  }
  std::array<int, kMaxShards> held{};
  for (const int b : component) ++held[static_cast<std::size_t>(bodies[static_cast<std::size_t>(b)].shard)];
  int to = 0;
  for (int k = 1; k < static_cast<int>(shards.size()); ++k)
    if (held[static_cast<std::size_t>(k)] > held[static_cast<std::size_t>(to)]) to = k;
  if (held[static_cast<std::size_t>(to)] == static_cast<int>(component.size())) return;
  std::sort(component.begin(), component.end());
  moving_pulls.clear();
  for (std::size_t h = 0; h < pulls.size(); ++h) {
    Pull& p = pulls[h];
    if (!p.constraint || !p.in_world || stamp[static_cast<std::size_t>(p.arriving)] != stamp_now) continue;
    if (bodies[static_cast<std::size_t>(p.arriving)].shard == to) continue;
    shard_of(p.arriving).world.removeMultiBodyConstraint(p.constraint.get());
    p.in_world = false;
    moving_pulls.push_back(static_cast<int>(h));
  }
  for (const int b : component)
    if (bodies[static_cast<std::size_t>(b)].shard != to) move(b, to);
  for (const int h : moving_pulls) {
    Pull& p = pulls[static_cast<std::size_t>(h)];
    shards[static_cast<std::size_t>(to)]->world.addMultiBodyConstraint(p.constraint.get());
    p.in_world = true;
  }
}

// The first step with kShardMinBodies live bodies or more: the bodies into shard_count_for()
// shards by place (spatial_split), then every pull into its bodies' shard, in handle order.
void PhysicsWorld::Impl::split() {
  std::vector<int> live_list;
  for (std::size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].multibody) live_list.push_back(static_cast<int>(i));
  bound_all();
  const std::vector<int> shard = spatial_split(live_list, spheres, shard_count_for(live_bodies));
  add_shards(*std::max_element(shard.begin(), shard.end()) + 1);
  lay_out(live_list, shard);
  for (Pull& p : pulls)
    if (p.constraint && bodies[static_cast<std::size_t>(p.arriving)].shard != bodies[static_cast<std::size_t>(p.receiving)].shard)
      unite(p.arriving);
  for (Pull& p : pulls)
    if (p.constraint && !p.in_world) {
      shard_of(p.arriving).world.addMultiBodyConstraint(p.constraint.get());
      p.in_world = true;
    }
  bound_all();
}

// Every live body (live_list, in index order) into shard[k], out of the one world they were
// all in, and the pulls out of it (for the caller to put back): each world's arrays in body
// order, as if its bodies had been added to it alone (moving them one by one would leave the
// first world's in the order of Bullet's swap-with-last removals, about 5 % slower to step:
// 380 against 360 us for 1024 bodies on one thread).
void PhysicsWorld::Impl::lay_out(const std::vector<int>& live_list, const std::vector<int>& shard) {
  for (Pull& p : pulls)
    if (p.in_world) {
      shard_of(p.arriving).world.removeMultiBodyConstraint(p.constraint.get());
      p.in_world = false;
    }
  for (auto it = live_list.rbegin(); it != live_list.rend(); ++it) detach(*it);
  std::vector<int> grounded = shards[0]->grounded;
  shards[0]->grounded.clear();
  for (std::size_t k = 0; k < live_list.size(); ++k) {
    attach(live_list[k], shard[k]);
    if (shard[k] != 0) ++moved;
  }
  for (const int b : grounded) {
    const Body& body = bodies[static_cast<std::size_t>(b)];
    shards[static_cast<std::size_t>(body.multibody ? body.shard : 0)]->grounded.push_back(b);
  }
}

// Before each step's collision detection (and body_penetrations'): every pair of bodies in
// different shards whose grown spheres overlap, found among the bodies in the overlap of their
// shards' bounds (none while the shards keep apart: a few box tests per step), seeds a unite.
void PhysicsWorld::Impl::keep_touching_bodies_together() {
  if (shards.size() < 2) return;
  seeds.clear();
  const auto box = [](const BodySphere& s) {
    return Eigen::AlignedBox3d(s.centre_W.array() - s.reach_m, s.centre_W.array() + s.reach_m);
  };
  for (std::size_t a = 0; a < shards.size(); ++a)
    for (std::size_t b = a + 1; b < shards.size(); ++b) {
      if (!shards[a]->bounds.intersects(shards[b]->bounds)) continue;
      near_a.clear();
      near_b.clear();
      for (std::size_t i = 0; i < bodies.size(); ++i) {
        if (!bodies[i].multibody) continue;
        const auto s = static_cast<std::size_t>(bodies[i].shard);
        if (s == a && box(spheres[i]).intersects(shards[b]->bounds)) near_a.push_back(static_cast<int>(i));
        if (s == b && box(spheres[i]).intersects(shards[a]->bounds)) near_b.push_back(static_cast<int>(i));
      }
      for (const int i : near_a)
        for (const int j : near_b)
          if (may_touch(spheres[static_cast<std::size_t>(i)], spheres[static_cast<std::size_t>(j)])) {
            seeds.push_back(std::min(i, j));
            break;
          }
    }
  if (seeds.empty()) return;
  std::sort(seeds.begin(), seeds.end());
  for (const int s : seeds) unite(s);
}

int PhysicsWorld::begin_step() {
  Impl& w = *impl_;
  if (w.shards.size() == 1 && w.live_bodies >= kShardMinBodies) w.split();
  w.keep_touching_bodies_together();
  return static_cast<int>(w.shards.size());
}

int PhysicsWorld::shards() const { return static_cast<int>(impl_->shards.size()); }
int PhysicsWorld::shard_of(int body) const { return impl_->live(body).shard; }

}  // namespace ftasim::engine
