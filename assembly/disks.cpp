// Projected rotor disks: grid-hashed pair search and the per-level area figures.
#include "assembly/disks.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "assembly/fractal.h"
#include "assembly/ids.h"
#include "assembly/module_geometry.h"
#include "assembly/rotor_set.h"

namespace ftasim::assembly {

namespace {
std::int64_t cell_key(std::int64_t ix, std::int64_t iy) { return ix * 0x100000001ll + iy; }
}  // namespace

DiskPairs disk_pairs(std::span<const Disk> disks, double touch_tolerance_m) {
  DiskPairs pairs;
  if (disks.empty()) return pairs;
  double largest = 0.0;
  for (const auto& d : disks) largest = std::max(largest, d.radius_m);
  const double cell_m = 2.0 * largest + 2.0 * touch_tolerance_m;
  std::unordered_map<std::int64_t, std::vector<int>> cells;
  cells.reserve(disks.size());
  std::vector<std::array<std::int64_t, 2>> cell_of(disks.size());
  for (std::size_t i = 0; i < disks.size(); ++i) {
    const auto ix = static_cast<std::int64_t>(std::floor(disks[i].centre_m.x() / cell_m));
    const auto iy = static_cast<std::int64_t>(std::floor(disks[i].centre_m.y() / cell_m));
    cell_of[i] = {ix, iy};
    cells[cell_key(ix, iy)].push_back(static_cast<int>(i));
  }
  for (std::size_t i = 0; i < disks.size(); ++i) {
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells.find(cell_key(cell_of[i][0] + dx, cell_of[i][1] + dy));
        if (it == cells.end()) continue;
        for (const int j : it->second) {
          if (j <= static_cast<int>(i)) continue;  // each unordered pair once
          const double distance = (disks[i].centre_m - disks[j].centre_m).norm();
          const double reach = disks[i].radius_m + disks[j].radius_m;
          if (std::abs(distance - reach) <= touch_tolerance_m) {
            ++pairs.touching;
          } else if (distance < reach) {
            ++pairs.overlapping;
          }
        }
      }
    }
  }
  return pairs;
}

DiskReport disk_report(const ModuleSpec& spec, int level) {
  const ModuleGeometry g = module_geometry(spec);
  const std::int64_t modules = modules_in_level(level);
  DiskReport r;
  r.level = level;
  r.rotors = 4 * modules;
  // The assembly's base triangle has edge 2^(n+1) a.
  const double base_edge_m = std::ldexp(g.submodule_edge_m, level + 1);
  const double base_area_m2 = std::sqrt(3.0) / 4.0 * base_edge_m * base_edge_m;

  // The incircle of a submodule's base triangle (edge a) has radius a / (2 sqrt 3).
  const double incircle_m = g.submodule_edge_m / (2.0 * std::sqrt(3.0));
  std::vector<Disk> disks;
  disks.reserve(static_cast<std::size_t>(r.rotors));
  for (std::int64_t m = 0; m < modules; ++m) {
    for (int s = 0; s < 4; ++s) {
      const Eigen::Vector3d c =
          submodule_centre_lattice(ModuleId{static_cast<std::int32_t>(m)}, level, s).position(g.submodule_circumradius_m);
      disks.push_back(Disk{c.head<2>(), incircle_m});
    }
  }
  const DiskPairs incircles = disk_pairs(disks);
  r.overlapping_pairs = incircles.overlapping;
  r.touching_pairs = incircles.touching;
  r.disk_area_over_base_area = static_cast<double>(r.rotors) * std::numbers::pi * incircle_m * incircle_m / base_area_m2;

  disks.clear();
  for (const auto& rotor : assembly_rotors(spec, level)) disks.push_back(Disk{rotor.pos_m.head<2>(), spec.rotor.radius_m});
  const DiskPairs props = disk_pairs(disks);
  r.prop_overlapping_pairs = props.overlapping;
  r.prop_touching_pairs = props.touching;
  r.prop_disk_area_over_base_area =
      static_cast<double>(r.rotors) * std::numbers::pi * spec.rotor.radius_m * spec.rotor.radius_m / base_area_m2;
  return r;
}

}  // namespace ftasim::assembly
