# Seventeen scattered Tetracopters, one more than a 2-assembly needs, assemble themselves into one
# although two of them have a weak rotor: each one's top rotor gives half its thrust (known from
# the start). The planner leaves one module out as a spare, a faulty one where that keeps more
# control margin, and places the rest where the finished assembly and every 1-assembly on the way
# keep the most (fault-aware assignment); then all fly in as in self_assembly_level2.yaml. The
# spare stays where it rests.
format: ftasim/1
description: "Seventeen scattered Tetracopters, two with a rotor at half thrust, assemble a 2-assembly and leave a spare."

assembly:
  level: 2
  goal: {position_m: [0, 0, 3.5], yaw_deg: 0}

scatter:
  count: 17  # one spare
  box: {min_m: [-5, -5, 0], max_m: [5, 5, 0]}
  min_separation_m: 1.0
  faulty:
    - {count: 2, faults: [{k: 3, mode: degraded, factor: 0.5}]}

sim:
  duration_s: 60
