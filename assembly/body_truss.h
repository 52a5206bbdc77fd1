// A flying rigid body's truss, set up once, and its load solve per record step: gravity, the inertial loads of its measured motion, rotor and drag loads in; member forces and each latch's load out.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "assembly/assembly_mass.h"
#include "assembly/fractal.h"
#include "assembly/mass_properties.h"
#include "assembly/module_spec.h"
#include "assembly/port_loads.h"
#include "assembly/truss.h"
#include "assembly/truss_loads.h"
#include "assembly/truss_solve.h"

namespace ftasim::assembly {

// The body's motion over the step whose loads are solved, in its own axes (frame B: the
// assembly's axes, which are the truss's), about its centre of mass. The inertial load of a mass
// at r from the com is -m (a + alpha x r + omega x (omega x r)); gravity is a field too.
struct BodyMotion {
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();  // relative to the group's geometric centre (the truss's origin)
  Eigen::Vector3d gravity_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  // of the com
  Eigen::Vector3d alpha_rad_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_rad_s = Eigen::Vector3d::Zero();
};

// The external loads besides gravity, body axes: per rotor (module order, rotors 1..4 of each)
// its thrust at its hub and its couple (reaction, friction, spin-up and gyroscopic torques); per
// module a force at its centroid and a couple (its drag).
struct BodyExternalLoads {
  std::span<const Eigen::Vector3d> rotor_force_N, rotor_couple_Nm;
  std::span<const Eigen::Vector3d> module_force_N, module_couple_Nm;
};

struct BodyTrussResult {
  std::vector<double> axial_force_N;  // per member: the body's modules in order, 24 each (submodule s, edge e at 6 s + e)
  std::vector<PortLoad> ports;        // every port between two of the body's modules, in assembly_ports order
  // The largest support reaction: the loads' imbalance, what the measured motion and the model
  // of the loads disagree by (rounding when they agree).
  double residual_N = 0.0;
};

// Modules of one group of the fractal (ids 0 .. 4^level - 1 within it, increasing), with the
// payloads on them; each module's mass properties (payloads included) with its com relative to
// the group's centre and its inertia about that com, as the body's rigid model has them (the
// inertial loads use them: the lumped joint masses give the mass and its first moment, the
// remainder of each module's inertia enters as a couple). The stiffness is factored here, once;
// TrussError when the body's pin-jointed truss is a mechanism (a group not complete: modules
// joined at single corners turn about them).
class BodyTruss {
 public:
  BodyTruss(const ModuleSpec& spec, int level, std::span<const ModuleId> modules, bool with_latch,
            std::span<const VertexMass> payloads, std::span<const MassProperties> module_mass);

  // Throws std::invalid_argument when a span's length does not fit the body.
  void solve(const BodyMotion& motion, const BodyExternalLoads& loads, BodyTrussResult& out) const;

  const Truss& truss() const { return solver_.truss(); }
  // The ports between two of the body's modules, in the order solve() gives their loads.
  std::vector<Port> ports() const;
  std::size_t modules() const { return modules_.size(); }
  // For the tests: each module's lumped joint masses, and the joint loads of the last solve split
  // by module (module m's own loads at its joints: what its side of a shared joint receives).
  const std::vector<JointMass>& joint_masses(std::size_t module) const { return module_[module].masses; }
  std::span<const Eigen::Vector3d> last_module_loads(std::size_t module) const;
  const std::vector<int>& module_joints(std::size_t module) const { return module_[module].joints; }

 private:
  struct Module {
    std::vector<int> joints;                // its ten joints, in the order its submodules meet them
    std::vector<JointMass> masses;          // lumped, each joint's index into `joints` as .joint
    std::vector<Eigen::Vector3d> q_m;       // each joint from their centroid (the couple's arms)
    Eigen::Matrix3d couple_inverse;         // (sum |q|^2 I - q q^T)^-1: couple -> lambda, F_k = lambda x q_k
    Eigen::Vector3d com_m;                  // relative to the group's centre
    Eigen::Matrix3d residual_inertia_kgm2;  // its inertia about its com less that of the lumped masses
    std::array<int, 4> corner_slot{};       // its corners' places in `joints`
  };
  struct RotorMap {
    std::array<int, 4> slot{};              // the submodule's joints' places in the module's `joints`
    Eigen::Vector4d weight;                 // the hub's barycentric weights over them
    BaseCouple couple;                      // joints as places in `joints`
  };
  struct PortMap {
    PortLoad load;                          // port, joint
    int module_a = 0, module_b = 0;         // indices into modules_
    int slot_b = 0;                         // the joint's place among module_b's joints
    std::vector<std::pair<int, Eigen::Vector3d>> members_b;  // module_b's members there, unit vector away from the joint
  };
  std::vector<ModuleId> modules_;
  std::vector<Module> module_;
  std::vector<RotorMap> rotor_;
  std::vector<PortMap> port_;
  TrussSolver solver_;
  mutable std::vector<Eigen::Vector3d> local_;  // per module, per joint: its own loads (10 per module)
  mutable std::vector<Eigen::Vector3d> joint_load_;
};

}  // namespace ftasim::assembly
