// Fault-aware slot assignment: modules with known rotor faults placed where the finished assembly keeps the most control margin, the healthy ones assigned optimally around them.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "assembly/module_spec.h"
#include "planning/assignment.h"

namespace ftasim::planning {

// A module with known faults: its four rotors' thrust factors (1 healthy, 0 off, f in (0, 1)
// degraded), rotor k + 1 at index k.
struct FaultyModule {
  int module = 0;  // the candidate's column in the cost matrix
  std::array<double, 4> thrust_factor{1.0, 1.0, 1.0, 1.0};
};

struct FaultAwareAssignment {
  Assignment assignment;            // slot -> candidate; faulty candidates left out are spares
  double margin = 0.0;              // the finished assembly's control margin (PHYSICS.md 6's model)
  double healthy_margin = 0.0;      // the same assembly without faults
  std::int64_t placements = 0;      // placements of the faulty modules evaluated
};

// Slots of the target n-assembly (`level`, modules of `spec`) against candidates (columns of
// `cost`, slots <= candidates). The faulty modules' slots are enumerated exactly (each faulty
// module in any free slot, or left out as a spare where enough healthy candidates remain); a
// placement is admissible when the finished assembly and every complete group on the way
// (each level-k group, k >= 1, that holds a faulty module, flown alone before it docks on) can
// hover with a control margin of at least `min_margin_share` of its healthy margin. Among
// admissible placements the largest finished margin wins (ties within 1e-9 of it), then the
// smallest total cost, the healthy candidates assigned to the other slots by
// optimal_assignment for each placement. The margin is exact (every facet) up to level 2; from
// level 3 on, the certified lower bound of assembly::control_margin_bounds. Not feasible when no
// placement is admissible or the healthy candidates cannot fill the rest.
// `check_point` is called before each margin not yet known is computed (the long part; it may
// throw to stop).
inline constexpr double kMinMarginShare = 0.25;  // the default share of the healthy margin kept
FaultAwareAssignment fault_aware_assignment(const assembly::ModuleSpec& spec, int level, const Eigen::MatrixXd& cost,
                                            std::span<const FaultyModule> faulty, double min_margin_share = kMinMarginShare,
                                            const std::function<void()>& check_point = {});

}  // namespace ftasim::planning
