// Standard gravity: the one value every part of ftasim (allocation, control, the Bullet world, outputs, benchmarks) uses.
#pragma once

namespace ftasim::assembly {

// ISO 80000-3 standard acceleration of gravity; the world's gravity points along -z.
inline constexpr double kGravity_m_s2 = 9.80665;

}  // namespace ftasim::assembly
