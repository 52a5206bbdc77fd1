// Rigid-body mass properties (mass, centre of mass, inertia about it) and the parallel-axis sum.
#pragma once

#include <span>

#include <Eigen/Core>

namespace ftasim::assembly {

struct MassProperties {
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();  // about com_m, in the frame of com_m
};

// m (|d|^2 1 - d d^T): the inertia a point mass m at offset d adds about the origin.
Eigen::Matrix3d parallel_axis_kgm2(double mass_kg, const Eigen::Vector3d& offset_m);

MassProperties point_mass(double mass_kg, const Eigen::Vector3d& pos_m);
// Thin uniform rod from a to b.
MassProperties thin_rod(double mass_kg, const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m);
// Solid uniform box, axis-aligned, of full side lengths `size_m`.
MassProperties solid_box(double mass_kg, const Eigen::Vector3d& centre_m, const Eigen::Vector3d& size_m);

// The same body moved by `offset_m` (inertia about its own com is unchanged).
MassProperties translated(const MassProperties& body, const Eigen::Vector3d& offset_m);

// The composite of rigidly joined bodies: masses add, the com is the mass-weighted mean, and each
// body's inertia moves to the composite com by the parallel-axis theorem.
MassProperties combine(std::span<const MassProperties> bodies);

// Inertia of the body about an arbitrary point (not its com).
Eigen::Matrix3d inertia_about_kgm2(const MassProperties& body, const Eigen::Vector3d& point_m);

}  // namespace ftasim::assembly
