// Rotor disks projected on the horizontal plane: overlapping and touching pairs, and area ratios.
#pragma once

#include <span>

#include <Eigen/Core>

#include "assembly/module_spec.h"

namespace ftasim::assembly {

struct Disk {
  Eigen::Vector2d centre_m;
  double radius_m = 0.0;
};

struct DiskPairs {
  std::int64_t overlapping = 0;  // centre distance below the sum of the radii by more than the tolerance
  std::int64_t touching = 0;     // centre distance equal to the sum of the radii within the tolerance
};

// Pairs of disks that overlap or touch, found through a uniform grid of cells one largest
// diameter wide (each disk only meets disks in its own and the eight neighbouring cells), so the
// cost is linear in the disk count, not quadratic.
DiskPairs disk_pairs(std::span<const Disk> disks, double touch_tolerance_m = 1e-9);

struct DiskReport {
  int level = 0;
  std::int64_t rotors = 0;
  // The area analysis of PHYSICS.md: each submodule's base-triangle incircle on its vertical axis.
  std::int64_t overlapping_pairs = 0;
  std::int64_t touching_pairs = 0;
  double disk_area_over_base_area = 0.0;
  // The real propellers at the real rotor hubs.
  std::int64_t prop_overlapping_pairs = 0;
  std::int64_t prop_touching_pairs = 0;
  double prop_disk_area_over_base_area = 0.0;
};

DiskReport disk_report(const ModuleSpec& spec, int level);

}  // namespace ftasim::assembly
