// Assembly plan: who goes to which slot, in which order the groups of the fractal dock, and every body's timed flight there — the scripts that fly the scattered modules into the target n-assembly.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "assembly/module_spec.h"
#include "engine/scenario.h"
#include "planning/fault_aware_assignment.h"
#include "planning/transfer_planner.h"

namespace ftasim::planning {

// One module as it starts: its centre and heading, and whether it rests on the ground (then it
// takes off straight up first).
struct CandidateStart {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_deg = 0.0;
  bool on_ground = false;
  int fixed_slot = -1;  // >= 0: this module must take that slot
};

struct AssemblyProblem {
  assembly::ModuleSpec module;
  int level = 1;                                   // the target: 4^level modules
  Eigen::Vector3d goal_m = Eigen::Vector3d(0, 0, 2);  // the target's geometric centre
  double goal_yaw_deg = 0.0;
  std::vector<CandidateStart> candidates;          // at least 4^level; the others are spares
  std::vector<FaultyModule> faulty;                // candidates with known faults (FaultyModule::module: the candidate)
  std::vector<scenario::Obstacle> obstacles;
  scenario::PlanningSpec planning;
  double standoff_m = 0.5;                         // the staging stand-off (planning.standoff_m or docking.standoff_m)
  std::uint64_t seed = 1;                          // the run's: every OMPL query's seed is drawn from it
  Eigen::Vector3d field_min_m = Eigen::Vector3d(-20, -20, 0), field_max_m = Eigen::Vector3d(20, 20, 12);
  // Called before each transfer is planned (the long part): a caller's chance to stop the
  // planning by throwing (`ftasim run`'s Ctrl-C). Empty: never.
  std::function<void()> check_point;
};

// One timed flight of the plan: a body (named by its receiving module, whose script flies it)
// from `from` to `to`. Knots are the body's geometric centre (its group's), flown as a spline
// path from rest to rest.
enum class FlightKind { TakeOff, Transfer, Approach };
struct PlannedFlight {
  FlightKind kind = FlightKind::Transfer;
  int body = 0;    // the receiving module's slot id
  int level = 0;   // the flying body's level (its group: `level`, first module `body`)
  double depart_s = 0.0, arrive_s = 0.0;
  std::string planner;          // "vertical", "straight", "rrtconnect", "rrtstar" or "axial"
  std::int64_t iterations = 0;  // OMPL's
  double length_m = 0.0;
  std::vector<double> t_s;
  std::vector<Eigen::Vector4d> knots;  // x, y, z (m), yaw (deg)
};

// A group of the fractal as the schedule forms it: where, which of its four sub-assemblies
// dock onto sub-assembly 0 in which order, and when the last of them is in.
struct GroupSchedule {
  int level = 1;
  int first_module = 0;
  Eigen::Vector3d forming_centre_m = Eigen::Vector3d::Zero();
  std::vector<int> order;              // sub-assemblies 1..3 in the order they dock
  std::vector<double> approach_s;      // when each of them starts its final approach (same order)
  double formed_s = 0.0;               // the predicted latch of the last one
};

struct AssemblyPlan {
  bool planned = false;
  std::string why;  // when not
  FaultAwareAssignment assignment;     // slot -> candidate (spares unassigned)
  Eigen::MatrixXd cost;                // the assignment's costs (slot x candidate): straight-line flight time, s
  std::vector<PlannedFlight> flights;  // in the order they were planned
  std::vector<GroupSchedule> groups;   // level 1 first, the target last
  // Each candidate's script: waypoints of its own module centre (and yaw) on a spline path; empty
  // for a spare (it stays where it is).
  std::vector<std::vector<scenario::Waypoint>> scripts;
  std::vector<int> slot_of_candidate;  // -1: a spare
  double predicted_assembly_time_s = 0.0;
};

// Plans the self-assembly (docs/planning.md): the assignment (optimal, fault-aware with faulty
// modules), the schedule of the fractal's groups (each level-k group forms at its place: the
// target at the goal, a group that docks on at a distance out along its slot axis; its three
// arriving sub-assemblies fly to staging points, then in along their slot axes one after another,
// the last closing three ports) and every transfer (plan_transfer against the obstacles, the
// ground and the reservations of everything planned before). Deterministic in the problem.
AssemblyPlan plan_assembly(const AssemblyProblem& problem);

// The bounding sphere of a level-k body about its geometric centre: its tetrahedron's
// circumsphere grown by a rotor radius.
double body_radius_m(const assembly::ModuleSpec& spec, int level);

}  // namespace ftasim::planning
