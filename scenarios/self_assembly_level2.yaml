# Sixteen Tetracopters resting on a 10 m x 10 m field (open sky) take off and assemble themselves
# into a hovering 2-assembly at the goal: four 1-assemblies form at once, three of them away from
# the goal, then fly in and dock onto the fourth. The field is drawn from the run's seed (scatter:
# another --seed, another field); the planner decides the rest (ftasim plan writes the plan).
format: ftasim/1
description: "Sixteen Tetracopters scattered on a 10 m field assemble themselves into a 2-assembly."

assembly:
  level: 2
  goal: {position_m: [0, 0, 3.5], yaw_deg: 0}

scatter:
  box: {min_m: [-5, -5, 0], max_m: [5, 5, 0]}
  min_separation_m: 1.0

sim:
  duration_s: 60
