// Compiling one body of the simulation from the Spec: mass properties, principal axes, rotors.
#include "engine/body_model.h"

#include <numbers>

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
  BodyModel b;
  b.level = body.level;
  b.first_module = body.first_module;
  // Every module carries the latch hardware that the *target* assembly calls for, whether it
  // starts free or already assembled: it is the same vehicle before and after docking.
  assembly::ModuleSpec spec = scenario.module;
  spec.latch.mode = assembly::latch_on(spec.latch, scenario.assembly.level) ? assembly::LatchMode::On
                                                                            : assembly::LatchMode::Off;
  std::vector<assembly::VertexMass> payloads;
  const std::int64_t count = assembly::modules_in_level(body.level);
  for (const auto& p : scenario.payloads) {
    const int local = p.module - body.first_module;
    if (local >= 0 && local < count) payloads.push_back({assembly::ModuleId{local}, p.vertex - 1, p.mass_kg});
  }
  // assembly_mass lays out a level-L assembly with modules 0 .. 4^L - 1: the body's own modules
  // in its own geometric frame.
  const assembly::AssemblyMass am = assembly::assembly_mass(spec, body.level, payloads);
  b.mass_G = am.total;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(b.mass_G.inertia_kgm2);
  b.principal_moments_kgm2 = eig.eigenvalues();
  b.principal_axes_B = eig.eigenvectors();
  if (b.principal_axes_B.determinant() < 0) b.principal_axes_B.col(2) *= -1.0;  // keep it a rotation

  const assembly::ModuleGeometry geometry = assembly::module_geometry(spec);
  const double unit_m = geometry.submodule_circumradius_m;
  b.module_circumradius_m = geometry.module_circumradius_m;
  for (std::int64_t m = 0; m < count; ++m) {
    const assembly::ModuleId local{static_cast<std::int32_t>(m)};
    b.modules.push_back(assembly::ModuleId{body.first_module + local.value});
    b.module_centres_B.push_back(assembly::module_centre_lattice(local, body.level).position(unit_m) - b.mass_G.com_m);
  }
  // Per-module mass properties: the module itself plus the payloads at its vertices.
  const assembly::MassProperties module = assembly::module_mass_properties(spec, assembly::latch_on(spec.latch, 0));
  for (std::int64_t m = 0; m < count; ++m) {
    const Eigen::Vector3d centre = b.module_centres_B[static_cast<std::size_t>(m)];
    std::vector<assembly::MassProperties> parts{assembly::translated(module, centre)};
    for (const auto& p : payloads)
      if (p.module.value == m) parts.push_back(assembly::point_mass(p.mass_kg, centre + geometry.vertices_B[p.vertex]));
    b.module_mass_B.push_back(assembly::combine(parts));
  }
  // Spanning tree of the latch graph: every port joins two modules.
  std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(count));
  for (const auto& port : assembly::assembly_ports(body.level)) {
    neighbours[port.module_a.value].push_back(port.module_b.value);
    neighbours[port.module_b.value].push_back(port.module_a.value);
  }
  b.tree_parent.assign(static_cast<std::size_t>(count), -2);
  b.tree_parent[0] = -1;
  b.tree_order = {0};
  for (std::size_t head = 0; head < b.tree_order.size(); ++head)
    for (const int n : neighbours[b.tree_order[head]])
      if (b.tree_parent[n] == -2) {
        b.tree_parent[n] = b.tree_order[head];
        b.tree_order.push_back(n);
      }
  for (auto r : assembly::assembly_rotors(spec, body.level)) {
    r.id = assembly::RotorId{r.id.value + 4 * body.first_module};
    b.rotors.push_back(r);
  }
  return b;
}

}  // namespace ftasim::engine
