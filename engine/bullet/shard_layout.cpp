// ShardLayout: the shard count, the contact margin and the spatial split of PhysicsWorld's shards.
#include "engine/bullet/shard_layout.h"

#include <algorithm>
#include <bit>
#include <span>

namespace ftasim::engine {

int shard_count_for(int live_bodies) {
  if (live_bodies < kShardMinBodies) return 1;
  const unsigned share = static_cast<unsigned>(live_bodies / kBodiesPerShard);
  return std::min(kMaxShards, static_cast<int>(std::bit_floor(share)));
}

double contact_margin_m(double radius_m) { return 0.05 + 0.04 * radius_m; }

namespace {
void split(std::span<int> bodies, const std::vector<BodySphere>& spheres, int parts, std::vector<std::vector<int>>& out) {
  if (parts == 1 || bodies.size() <= 1) {
    out.emplace_back(bodies.begin(), bodies.end());
    return;
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const int b : bodies) {
    lo = lo.cwiseMin(spheres[static_cast<std::size_t>(b)].centre_W);
    hi = hi.cwiseMax(spheres[static_cast<std::size_t>(b)].centre_W);
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  std::sort(bodies.begin(), bodies.end(), [&](int x, int y) {
    const double cx = spheres[static_cast<std::size_t>(x)].centre_W[axis], cy = spheres[static_cast<std::size_t>(y)].centre_W[axis];
    return cx < cy || (cx == cy && x < y);
  });
  const int left = parts / 2;
  const std::size_t cut = bodies.size() * static_cast<std::size_t>(left) / static_cast<std::size_t>(parts);
  split(bodies.first(cut), spheres, left, out);
  split(bodies.subspan(cut), spheres, parts - left, out);
}
}  // namespace

std::vector<int> spatial_split(const std::vector<int>& bodies, const std::vector<BodySphere>& spheres, int parts) {
  std::vector<int> order = bodies;
  std::vector<std::vector<int>> groups;
  split(order, spheres, parts, groups);
  std::erase_if(groups, [](const std::vector<int>& g) { return g.empty(); });
  for (auto& g : groups) std::sort(g.begin(), g.end());
  std::sort(groups.begin(), groups.end(), [](const auto& x, const auto& y) { return x.front() < y.front(); });
  std::vector<int> shard_of(spheres.size(), -1);
  for (std::size_t k = 0; k < groups.size(); ++k)
    for (const int b : groups[k]) shard_of[static_cast<std::size_t>(b)] = static_cast<int>(k);
  std::vector<int> out;
  out.reserve(bodies.size());
  for (const int b : bodies) out.push_back(shard_of[static_cast<std::size_t>(b)]);
  return out;
}

}  // namespace ftasim::engine
