// Initial overlaps: the ground by the bodies' lowest vertices, body pairs by Bullet's narrow phase over a world of just the bodies.
#include "engine/initial_contacts.h"

#include <algorithm>
#include <limits>

#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/tetrahedron.h"
#include "engine/body_model.h"
#include "engine/body_runtime.h"
#include "engine/bullet/physics_world.h"

namespace ftasim::engine {

double lowest_point_below_centre_m(const assembly::ModuleSpec& module, int level, const std::array<double, 3>& rpy_deg) {
  const double unit_m = assembly::module_geometry(module).submodule_circumradius_m;
  const Eigen::Matrix3d R_WB = rotation_from_rpy_deg(rpy_deg);
  const Eigen::RowVector3d up = R_WB.row(2);  // z of a body-frame vector, in the world
  double lowest = std::numeric_limits<double>::infinity();
  const std::int32_t count = static_cast<std::int32_t>(assembly::modules_in_level(level));
  for (std::int32_t m = 0; m < count; ++m)
    for (int j = 0; j < 4; ++j)
      lowest = std::min(lowest, up.dot(assembly::module_vertex_lattice(assembly::ModuleId{m}, level, j).position(unit_m)));
  return lowest;
}

double resting_centre_height_m(const assembly::ModuleSpec& module, int level, const std::array<double, 3>& rpy_deg) {
  return kModuleColliderMargin_m - lowest_point_below_centre_m(module, level, rpy_deg);
}

std::vector<InitialOverlap> initial_overlaps(const scenario::Scenario& scenario, double tolerance_m) {
  const std::size_t n = scenario.initial.size();
  std::vector<BodyModel> models;
  std::vector<BodyState> states;
  models.reserve(n);
  for (const scenario::InitialBody& body : scenario.initial) {
    models.push_back(compile_body(scenario, body));
    states.push_back(initial_state(models.back(), body));
  }
  // The ground: each body's lowest module vertex, as the colliders place them.
  std::vector<InitialOverlap> ground(n);
  const auto& p = assembly::vertex_directions();
  for (std::size_t b = 0; b < n; ++b) {
    const Eigen::Matrix3d R_WB = states[b].q_WB.toRotationMatrix();
    double lowest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& centre : models[b].module_centres_B)
      for (const Eigen::Vector3d& direction : p)
        lowest = std::min(lowest, (states[b].com_W + R_WB * (centre + models[b].module_circumradius_m * direction)).z());
    ground[b] = {static_cast<int>(b), kGround, -1, -lowest, lowest};
  }
  // Body pairs and obstacles: Bullet's colliders in a world of their own (one body and no
  // obstacle need none).
  std::vector<BodyPenetration> pairs;
  std::vector<ObstaclePenetration> obstacles;
  if (n > 1 || (n > 0 && !scenario.obstacles.empty())) {
    PhysicsWorld world(1.0 / scenario.sim.physics_rate_hz, field_of(scenario));
    for (std::size_t b = 0; b < n; ++b) world.add_body(models[b], states[b], scenario.assembly.representation);
    pairs = world.body_penetrations();  // world indices are the bodies' indices: added in order
    obstacles = world.obstacle_penetrations();
  }
  std::vector<InitialOverlap> out;
  for (std::size_t b = 0; b < n; ++b) {
    if (ground[b].depth_m > tolerance_m) out.push_back(ground[b]);
    for (const ObstaclePenetration& o : obstacles)
      // Not even touching: a flying body that touches an obstacle strikes it (Simulation::sense),
      // and it does so once its collider, the solid grown by the margin, meets the obstacle.
      if (o.body == static_cast<int>(b) && o.depth_m + kModuleColliderMargin_m > 0.0)
        out.push_back({o.body, kObstacle, o.obstacle, o.depth_m + kModuleColliderMargin_m, 0.0});
    for (const BodyPenetration& pair : pairs)
      if (pair.body_b == static_cast<int>(b) && pair.depth_m > tolerance_m)
        out.push_back({pair.body_b, pair.body_a, -1, pair.depth_m, 0.0});
  }
  return out;
}

}  // namespace ftasim::engine
