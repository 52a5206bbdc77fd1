// Aerodynamic drag summed over a body's modules.
#include "engine/drag.h"

namespace ftasim::engine {

Wrench body_drag(std::span<const Eigen::Vector3d> module_centres_B, const assembly::DragSpec& drag,
                 const Eigen::Vector3d& velocity_B, const Eigen::Vector3d& omega_B) {
  const Eigen::Vector3d k(drag.linear_N_per_m2s2[0], drag.linear_N_per_m2s2[1], drag.linear_N_per_m2s2[2]);
  const Eigen::Vector3d k_rot(drag.angular_Nm_per_rad2s2[0], drag.angular_Nm_per_rad2s2[1], drag.angular_Nm_per_rad2s2[2]);
  Wrench w;
  for (const auto& r : module_centres_B) {
    const Eigen::Vector3d u = velocity_B + omega_B.cross(r);
    const Eigen::Vector3d f = -k.cwiseProduct(u.cwiseProduct(u.cwiseAbs()));
    w.force_B += f;
    w.torque_B += r.cross(f);
  }
  w.torque_B -= static_cast<double>(module_centres_B.size()) * k_rot.cwiseProduct(omega_B.cwiseProduct(omega_B.cwiseAbs()));
  return w;
}

}  // namespace ftasim::engine
