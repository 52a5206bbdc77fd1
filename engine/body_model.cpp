// Compiling one body of the simulation from the Spec: mass properties, principal axes, rotors.
#include "engine/body_model.h"

#include <algorithm>
#include <numbers>
#include <stdexcept>

#include <fmt/core.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "assembly/assembly_mass.h"
#include "assembly/fractal.h"
#include "assembly/module_geometry.h"
#include "assembly/module_parts.h"
#include "assembly/rotor_set.h"

namespace ftasim::engine {

Eigen::Matrix3d rotation_from_rpy_deg(const std::array<double, 3>& rpy_deg) {
  const double k = std::numbers::pi / 180.0;
  return (Eigen::AngleAxisd(rpy_deg[2] * k, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_deg[1] * k, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_deg[0] * k, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

BodyModel compile_body(const scenario::Scenario& scenario, const scenario::InitialBody& body) {
  std::vector<assembly::ModuleId> modules(static_cast<std::size_t>(assembly::modules_in_level(body.level)));
  for (std::size_t i = 0; i < modules.size(); ++i) modules[i] = assembly::ModuleId{body.first_module + static_cast<std::int32_t>(i)};
  return compile_group_body(scenario, body.level, body.first_module, modules);
}

BodyModel compile_group_body(const scenario::Scenario& scenario, int group_level, int group_first_module,
                             std::span<const assembly::ModuleId> modules) {
  // The id table below is one int per module of the group: bounded by the largest assembly.
  if (group_level < 0 || group_level > scenario::kMaxLevel)
    throw std::invalid_argument(fmt::format("group level {} is outside 0..{}", group_level, scenario::kMaxLevel));
  const std::int64_t count = assembly::modules_in_level(group_level);
  if (group_first_module < 0 || group_first_module % count != 0)
    throw std::invalid_argument(
        fmt::format("a level-{} group starts at a multiple of {}, not at module {}", group_level, count, group_first_module));
  if (modules.empty()) throw std::invalid_argument("a body needs at least one module");
  // Index of each present module by its local id in the group (-1: absent).
  std::vector<int> index_of_local(static_cast<std::size_t>(count), -1);
  for (std::size_t i = 0; i < modules.size(); ++i) {
    const std::int64_t local = std::int64_t{modules[i].value} - group_first_module;
    if (local < 0 || local >= count)
      throw std::invalid_argument(fmt::format("module {} is not in the level-{} group of modules {}..{}", modules[i].value,
                                              group_level, group_first_module, group_first_module + count - 1));
    if (i > 0 && modules[i].value <= modules[i - 1].value)
      throw std::invalid_argument(fmt::format("module ids must be strictly increasing ({} after {})", modules[i].value,
                                              modules[i - 1].value));
    index_of_local[static_cast<std::size_t>(local)] = static_cast<int>(i);
  }
  const auto local_of = [&](std::size_t i) { return assembly::ModuleId{modules[i].value - group_first_module}; };

  BodyModel b;
  b.level = group_level;
  b.first_module = group_first_module;
  b.modules.assign(modules.begin(), modules.end());
  // Every module carries the latch hardware that the *target* assembly calls for, whether it
  // starts free or already assembled: it is the same vehicle before and after docking.
  assembly::ModuleSpec spec = scenario.module;
  spec.latch.mode = assembly::latch_on(spec.latch, scenario.assembly.level) ? assembly::LatchMode::On
                                                                            : assembly::LatchMode::Off;
  const assembly::ModuleGeometry geometry = assembly::module_geometry(spec);
  const double unit_m = geometry.submodule_circumradius_m;
  b.module_circumradius_m = geometry.module_circumradius_m;
  const assembly::MassProperties module = assembly::module_mass_properties(spec, assembly::latch_on(spec.latch, 0));

  // Payloads on present modules, in the Spec's order (local ids).
  std::vector<assembly::VertexMass> payloads;
  for (const auto& p : scenario.payloads) {
    const std::int64_t local = std::int64_t{p.module} - group_first_module;
    if (local >= 0 && local < count && index_of_local[static_cast<std::size_t>(local)] >= 0)
      payloads.push_back({assembly::ModuleId{static_cast<std::int32_t>(local)}, p.vertex - 1, p.mass_kg});
  }
  // The composite, summed in exactly the order assembly_mass sums a complete group (modules, then
  // the point masses at their lattice vertices): a complete group gives assembly/'s numbers to the
  // last bit.
  std::vector<Eigen::Vector3d> centres_G;  // module centroids relative to G
  centres_G.reserve(modules.size());
  std::vector<assembly::MassProperties> parts;
  parts.reserve(modules.size() + payloads.size());
  for (std::size_t i = 0; i < modules.size(); ++i) {
    centres_G.push_back(assembly::module_centre_lattice(local_of(i), group_level).position(unit_m));
    parts.push_back(assembly::translated(module, centres_G.back()));
  }
  for (const auto& e : payloads)
    parts.push_back(assembly::point_mass(e.mass_kg, assembly::module_vertex_lattice(e.module, group_level, e.vertex).position(unit_m)));
  b.mass_G = assembly::combine(parts);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(b.mass_G.inertia_kgm2);
  b.principal_moments_kgm2 = eig.eigenvalues();
  b.principal_axes_B = eig.eigenvectors();
  if (b.principal_axes_B.determinant() < 0) b.principal_axes_B.col(2) *= -1.0;  // keep it a rotation

  for (const auto& c : centres_G) b.module_centres_B.push_back(c - b.mass_G.com_m);
  // Per-module mass properties: the module itself plus the payloads at its vertices.
  for (std::size_t i = 0; i < modules.size(); ++i) {
    const Eigen::Vector3d centre = b.module_centres_B[i];
    std::vector<assembly::MassProperties> own{assembly::translated(module, centre)};
    for (const auto& p : payloads)
      if (p.module == local_of(i)) own.push_back(assembly::point_mass(p.mass_kg, centre + geometry.vertices_B[p.vertex]));
    b.module_mass_B.push_back(assembly::combine(own));
  }
  // Spanning tree of the latch graph: every port of the group whose two modules are present
  // joins them.
  std::vector<std::vector<int>> neighbours(modules.size());
  for (const auto& port : assembly::assembly_ports(group_level)) {
    const int ia = index_of_local[static_cast<std::size_t>(port.module_a.value)];
    const int ib = index_of_local[static_cast<std::size_t>(port.module_b.value)];
    if (ia < 0 || ib < 0) continue;
    neighbours[static_cast<std::size_t>(ia)].push_back(ib);
    neighbours[static_cast<std::size_t>(ib)].push_back(ia);
  }
  b.tree_parent.assign(modules.size(), -2);
  b.tree_parent[0] = -1;
  b.tree_order = {0};
  for (std::size_t head = 0; head < b.tree_order.size(); ++head)
    for (const int n : neighbours[static_cast<std::size_t>(b.tree_order[head])])
      if (b.tree_parent[static_cast<std::size_t>(n)] == -2) {
        b.tree_parent[static_cast<std::size_t>(n)] = b.tree_order[head];
        b.tree_order.push_back(n);
      }
  if (b.tree_order.size() != modules.size()) {
    const auto missing = std::find(b.tree_parent.begin(), b.tree_parent.end(), -2) - b.tree_parent.begin();
    throw std::invalid_argument(fmt::format("modules {} and {} of one body are not connected through ports",
                                            modules[0].value, modules[static_cast<std::size_t>(missing)].value));
  }
  // Rotors of the present modules, as assembly_rotors places them (the same expression, so a
  // complete group gives its rotors exactly), with global flat ids.
  for (std::size_t i = 0; i < modules.size(); ++i)
    for (int k = 1; k <= 4; ++k) {
      const assembly::RotorGeometry& r = geometry.rotors[static_cast<std::size_t>(k - 1)];
      b.rotors.push_back(assembly::Rotor{assembly::RotorId::of(modules[i], k), centres_G[i] + r.pos_B, r.axis_B, r.spin,
                                         r.efficiency});
    }
  return b;
}

}  // namespace ftasim::engine
