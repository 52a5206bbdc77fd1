// engine::Model: everything of a simulation that does not change between two merges (a merge is the one place it is recompiled).
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "engine/body_runtime.h"
#include "engine/docking.h"
#include "engine/rotor_bank.h"
#include "engine/scenario.h"

namespace ftasim::engine {

// Two current bodies that the target assembly joins and docking_pair accepts: a latch pair,
// watched while both fly (its latch, capture and back-off are the State's: LatchPairState).
struct LatchPairDesign {
  int body_a = 0, body_b = 0;  // indices into the current bodies, body_a < body_b
  DockingPair pair;
  int arriving() const { return pair.arriving == 0 ? body_a : body_b; }
  int receiving() const { return pair.arriving == 0 ? body_b : body_a; }
};

// One merge: which two bodies made which (BodyId values). The model's history: a restored state
// recompiles each body's model and script from the initial bodies and these.
struct MergeRecord {
  std::uint64_t receiving = 0, arriving = 0, merged = 0;
};

template <class V>
void visit_fields(V& v, MergeRecord& m) {
  v(m.receiving);
  v(m.arriving);
  v(m.merged);
}

// The compiled scenario as it flies now. Stages read it and write only the State (engine/state.h),
// except the merge, which recompiles it (the merged body, the rotor bank in the new body order,
// the latch pairs of the new bodies). Bodies are indexed alike in Model::bodies and State::bodies.
struct Model {
  double dt_s = 0;                     // the physics step
  std::int64_t control_every = 1;      // physics steps per control step
  std::int64_t record_every = 1;       // physics steps per recorded row
  std::int64_t total_steps = 0;        // of the planned duration
  std::vector<BodyDesign> bodies;      // the bodies flying now (a crashed one lies among them)
  RotorBank rotors;                    // every rotor, bodies in order, each body's contiguous
  std::vector<LatchPairDesign> pairs;  // the latch pairs watched
  int module_count = 0;
  std::deque<scenario::InitialBody> merged_scripts;  // the scripts of merged bodies (stable addresses)
  std::vector<MergeRecord> merge_log;                // every merge so far, in order
};

}  // namespace ftasim::engine
