// Aerodynamic drag summed over a body's modules.
#include "engine/drag.h"

#include <cmath>

namespace ftasim::engine {

Wrench body_drag(std::span<const Eigen::Vector3d> module_centres_B, const assembly::DragSpec& drag,
                 const Eigen::Vector3d& velocity_B, const Eigen::Vector3d& omega_B) {
  const double kx = drag.linear_N_per_m2s2[0], ky = drag.linear_N_per_m2s2[1], kz = drag.linear_N_per_m2s2[2];
  const double vx = velocity_B.x(), vy = velocity_B.y(), vz = velocity_B.z();
  const double ox = omega_B.x(), oy = omega_B.y(), oz = omega_B.z();
  // Scalar sums: a 1024-module body runs this every step.
  double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
  const Eigen::Vector3d* r = module_centres_B.data();
  const std::size_t n = module_centres_B.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double rx = r[i].x(), ry = r[i].y(), rz = r[i].z();
    // The module's air speed: the body's velocity plus omega x r.
    const double ux = vx + oy * rz - oz * ry, uy = vy + oz * rx - ox * rz, uz = vz + ox * ry - oy * rx;
    const double gx = -kx * ux * std::abs(ux), gy = -ky * uy * std::abs(uy), gz = -kz * uz * std::abs(uz);
    fx += gx;
    fy += gy;
    fz += gz;
    tx += ry * gz - rz * gy;
    ty += rz * gx - rx * gz;
    tz += rx * gy - ry * gx;
  }
  const auto spin_drag = [&](int axis, double w) {
    return -static_cast<double>(n) * drag.angular_Nm_per_rad2s2[axis] * w * std::abs(w);
  };
  return Wrench{Eigen::Vector3d(fx, fy, fz),
                Eigen::Vector3d(tx + spin_drag(0, ox), ty + spin_drag(1, oy), tz + spin_drag(2, oz))};
}

}  // namespace ftasim::engine
