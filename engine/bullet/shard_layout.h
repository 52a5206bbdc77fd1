// ShardLayout: when PhysicsWorld splits its bodies into Bullet worlds of their own (shards), how it splits them, and which bodies may touch (Bullet-free geometry).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace ftasim::engine {

// Below this many live bodies the world is one Bullet world, exactly as before shards existed:
// no scenario in scenarios/ comes near it (the largest has a few dozen bodies), so their outputs
// are those of one world (tests/tools/scenario_output_hashes_test.py). From it on, the first
// step splits the bodies into shard_count_for(live) worlds, stepped in parallel; the count
// depends on the bodies alone, never on the thread count (the determinism contract).
inline constexpr int kShardMinBodies = 512;
// A shard's share: each of Bullet's worlds steps at least this many bodies, so that its fixed
// cost per step (a few microseconds) stays small against its bodies' (about 0.35 us each).
inline constexpr int kBodiesPerShard = 256;
inline constexpr int kMaxShards = 8;

// 1 below kShardMinBodies; else the largest power of two up to live / kBodiesPerShard, at most kMaxShards.
int shard_count_for(int live_bodies);

// A body's bounding sphere about its base, grown by what Bullet's collision detection reaches
// beyond the colliders (contact_margin_m). reach_m < 0: no live body at that index.
struct BodySphere {
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  double reach_m = -1.0;
};

// How far beyond its colliders' bounding sphere (radius_m, the collision margin included) a body
// may make a contact: Bullet makes contact points up to the two margins plus the manifold's
// breaking threshold, which is gContactBreakingThreshold (0.02 m) times each shape's angular
// motion disc (at most twice the bounding radius), the smaller of the two shapes'. A fixed
// 5 cm more keeps the test clear of every rounding.
double contact_margin_m(double radius_m);

// Whether Bullet could make a contact between the two bodies where they are now (their grown
// spheres overlap). Bodies in different shards must never pass this: they go into one shard first.
inline bool may_touch(const BodySphere& a, const BodySphere& b) {
  const double r = a.reach_m + b.reach_m;
  return a.reach_m >= 0 && b.reach_m >= 0 && (a.centre_W - b.centre_W).squaredNorm() < r * r;
}

// The shard of each listed body (indices into spheres): a recursive median split by count along
// the longest axis of the centres (ties by body index), into `parts` groups numbered in order of
// their lowest body index, so that body order and shard order agree where the scene lays bodies
// out by index (each thread then steps the shards of the bodies its other stages own).
std::vector<int> spatial_split(const std::vector<int>& bodies, const std::vector<BodySphere>& spheres, int parts);

}  // namespace ftasim::engine
