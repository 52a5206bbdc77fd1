# Sixty-four Tetracopters resting on a 20 m x 20 m field take off and assemble themselves into a
# hovering 3-assembly (256 rotors) at the goal, 6 m up: sixteen 1-assemblies form at once, then
# four 2-assemblies (three of them out of the way), then three 16-module bodies fly in and dock
# onto the fourth. The field is drawn from the run's seed (scatter); the planner does the rest.
format: ftasim/1
description: "Sixty-four scattered Tetracopters assemble themselves into a 3-assembly."

assembly:
  level: 3
  goal: {position_m: [0, 0, 6], yaw_deg: 0}

scatter:
  box: {min_m: [-10, -10, 0], max_m: [10, 10, 0]}
  min_separation_m: 1.2

sim:
  duration_s: 75
  record_rate_hz: 25
