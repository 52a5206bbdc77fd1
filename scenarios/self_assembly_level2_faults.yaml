# Sixteen scattered Tetracopters assemble themselves into a 2-assembly although two of them have a
# weak rotor: each one's top rotor gives half its thrust (known from the start). The planner
# places those two where the finished assembly and every 1-assembly on the way keep the most
# control margin (fault-aware assignment), then flies them all in as in self_assembly_level2.yaml.
format: ftasim/1
description: "Sixteen scattered Tetracopters, two with a rotor at half thrust, assemble themselves into a 2-assembly."

assembly:
  level: 2
  goal: {position_m: [0, 0, 3.5], yaw_deg: 0}

scatter:
  box: {min_m: [-5, -5, 0], max_m: [5, 5, 0]}
  min_separation_m: 1.0
  faulty:
    - {count: 2, faults: [{k: 3, mode: degraded, factor: 0.5}]}

sim:
  duration_s: 60
