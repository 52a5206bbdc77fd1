// Aerodynamic drag of a rigid body of modules: each module's quadratic drag at its own velocity.
#pragma once

#include <span>

#include <Eigen/Core>

#include "assembly/module_spec.h"
#include "engine/body_state.h"

namespace ftasim::engine {

// Each module sees the air at v + omega x r (body axes, r from the com); its force is
// -k u|u| per axis and its own rotational drag -k_rot omega|omega|. For one module at its com
// this is PHYSICS.md's body drag; for an assembly it adds the drag that rotation causes on the
// outer modules, which a single lumped coefficient would miss.
Wrench body_drag(std::span<const Eigen::Vector3d> module_centres_B, const assembly::DragSpec& drag,
                 const Eigen::Vector3d& velocity_B, const Eigen::Vector3d& omega_B);

}  // namespace ftasim::engine
