// The loads the assembly's truss carries at its joints: each part's weight split over joints as PHYSICS.md 5 asks, rotor thrusts and reaction couples, payloads; the structural cases rest, top and corners.
#pragma once

#include <array>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "assembly/fractal.h"

#include "assembly/module_spec.h"
#include "assembly/truss.h"

namespace ftasim::assembly {

// The truss's joints by lattice point (built once: a lookup per part).
class TrussJointIndex {
 public:
  explicit TrussJointIndex(const Truss& truss);
  int operator()(const LatticePoint& p) const;  // std::invalid_argument for a point that is no joint

 private:
  std::unordered_map<LatticePoint, int, LatticePointHash> index_;
};

// The four joints of submodule `sub` (0..3) of module `module` of the level-`level` assembly, in
// vertex order p_1..p_4 (the first three its horizontal base).
std::array<int, 4> submodule_joints(const TrussJointIndex& joint, int level, int module, int sub);

// Weights w (sum 1, sum w_i x_i = point) of `point_m` over four joints: a force split by them
// keeps its resultant and its moment about any point.
Eigen::Vector4d barycentric_weights(const Truss& truss, const std::array<int, 4>& joints, const Eigen::Vector3d& point_m);

// A couple on a submodule as forces at its three base joints (add_base_couple), set up once.
struct BaseCouple {
  std::array<int, 3> joint{};
  std::array<Eigen::Vector3d, 3> q_m;  // each base joint from the base's centroid
  double sum_q2_m2 = 0.0;
  Eigen::Matrix3d vertical_inverse;    // (sum f, moment x, moment y) -> vertical forces f
};
BaseCouple base_couple(const Truss& truss, const std::array<int, 4>& submodule_joints);
// Adds the couple `couple_Nm` (body axes, the base horizontal) to the loads of the three base
// joints: tangential forces for its vertical part (as add_submodule_couple), vertical forces for
// its horizontal part; they sum to zero and their moment is the couple, exactly.
void add_base_couple(const BaseCouple& c, const Eigen::Vector3d& couple_Nm, Eigen::Vector3d* loads_at_joint[3]);

// A module's mass lumped at its ten joints, as weight_joint_loads splits it: for each joint its
// share of the rotor parts (barycentric), tubes, connectors, central plate and latch hardware
// (`with_latch`). Sum and first moment are the module's (module_mass_properties), exactly up to
// rounding; the plate in sixths when it is at the centre (an offset plate moves weight between
// opposite vertices so that the first moment stays).
struct JointMass {
  int joint = 0;
  double mass_kg = 0.0;
};
std::vector<JointMass> module_joint_masses(const ModuleSpec& spec, int level, const Truss& truss, const TrussJointIndex& joint,
                                           int module, bool with_latch);

// Where a module's parts load the truss (docs/structure.md): a part inside a submodule (motor,
// ESC, arm mount, propeller: at the rotor hub) over that submodule's four vertices by barycentric
// weights, so that its resultant and its moment about any point are kept; the central plate's
// parts (battery, electronics, wiring) in equal sixths on the six vertices of the module's
// central octahedron (whose centre the plate is); each tube half at each of its ends; each
// connector at its vertex; the latch hardware in quarters at the module's corners (when the
// assembly carries it). Gravity along -z, the assembly at zero attitude, joints as in `truss`
// (assembly_truss(submodule edge, level)).
std::vector<Eigen::Vector3d> weight_joint_loads(const ModuleSpec& spec, int level, const Truss& truss);

// A force `force_N` at `point_m` inside submodule `sub` of module `module` (both ids in the
// level-`level` assembly), split over the submodule's vertices by barycentric weights: added to
// `loads`.
void add_submodule_force(const Truss& truss, int level, int module, int sub, const Eigen::Vector3d& point_m,
                         const Eigen::Vector3d& force_N, std::vector<Eigen::Vector3d>& loads);

// A rotor's reaction torque about the vertical `torque_z_Nm` (a couple, which barycentric weights
// would drop) as tangential forces at the three base vertices of its submodule, about their
// centroid: they sum to zero and their moment is the couple, exactly.
void add_submodule_couple(const Truss& truss, int level, int module, int sub, double torque_z_Nm,
                          std::vector<Eigen::Vector3d>& loads);
// A general couple (body axes) on the submodule, as add_base_couple places it.
void add_submodule_couple(const Truss& truss, int level, int module, int sub, const Eigen::Vector3d& couple_Nm,
                          std::vector<Eigen::Vector3d>& loads);

// PHYSICS.md section 5's cases: standing on its three bottom corners under its own weight
// (`Rest`, the payload then on its top vertex); hovering with the payload hung from the top vertex
// (`Top`) or shared by the three bottom corners (`Corners`).
enum class TrussCase { Rest, Top, Corners };

struct TrussLoadCase {
  std::vector<Eigen::Vector3d> joint_load_N;  // per joint: what the joint receives (the supports' reactions aside)
  // Hovering: each rotor's thrust from the hover allocation with the rotors' upper bounds lifted
  // (a structural case, not a flight), flat rotor order; its reaction couple is in the loads.
  std::vector<double> rotor_thrust_N;
  // Whether the real rotors (within their speed bounds) could hover it; true at rest.
  bool hover_feasible = true;
  double weight_N = 0.0;  // the assembly's and the payload's
};

TrussLoadCase truss_load_case(const ModuleSpec& spec, int level, const Truss& truss, TrussCase which, double payload_kg);

// The joints of the assembly's top vertex and of its three bottom corners (p_1..p_3), in `truss`.
int top_vertex_joint(const Truss& truss, int level);
std::vector<int> bottom_corner_joints(const Truss& truss, int level);

}  // namespace ftasim::assembly
