// Rigid-body mass properties of simple parts and their parallel-axis composite.
#include "assembly/mass_properties.h"

namespace ftasim::assembly {

Eigen::Matrix3d parallel_axis_kgm2(double mass_kg, const Eigen::Vector3d& offset_m) {
  return mass_kg * (offset_m.squaredNorm() * Eigen::Matrix3d::Identity() - offset_m * offset_m.transpose());
}

MassProperties point_mass(double mass_kg, const Eigen::Vector3d& pos_m) {
  return MassProperties{mass_kg, pos_m, Eigen::Matrix3d::Zero()};
}

MassProperties thin_rod(double mass_kg, const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m) {
  const Eigen::Vector3d d = b_m - a_m;
  const double length = d.norm();
  const Eigen::Vector3d u = d / length;
  // m L^2 / 12 about every axis through the centre perpendicular to the rod, zero along it.
  const Eigen::Matrix3d inertia =
      mass_kg * length * length / 12.0 * (Eigen::Matrix3d::Identity() - u * u.transpose());
  return MassProperties{mass_kg, 0.5 * (a_m + b_m), inertia};
}

MassProperties solid_box(double mass_kg, const Eigen::Vector3d& centre_m, const Eigen::Vector3d& size_m) {
  const Eigen::Vector3d s2 = size_m.cwiseProduct(size_m);
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  inertia(0, 0) = mass_kg / 12.0 * (s2.y() + s2.z());
  inertia(1, 1) = mass_kg / 12.0 * (s2.x() + s2.z());
  inertia(2, 2) = mass_kg / 12.0 * (s2.x() + s2.y());
  return MassProperties{mass_kg, centre_m, inertia};
}

MassProperties translated(const MassProperties& body, const Eigen::Vector3d& offset_m) {
  MassProperties moved = body;
  moved.com_m += offset_m;
  return moved;
}

MassProperties combine(std::span<const MassProperties> bodies) {
  MassProperties total;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  for (const auto& b : bodies) {
    total.mass_kg += b.mass_kg;
    first_moment += b.mass_kg * b.com_m;
  }
  if (total.mass_kg <= 0.0) return total;
  total.com_m = first_moment / total.mass_kg;
  for (const auto& b : bodies) total.inertia_kgm2 += inertia_about_kgm2(b, total.com_m);
  return total;
}

Eigen::Matrix3d inertia_about_kgm2(const MassProperties& body, const Eigen::Vector3d& point_m) {
  return body.inertia_kgm2 + parallel_axis_kgm2(body.mass_kg, body.com_m - point_m);
}

}  // namespace ftasim::assembly
