# Sixteen Tetracopters resting on a field west of a colonnade assemble themselves into a 2-assembly
# east of it: seven pillars 7 m tall and 0.9 m thick stand 3 m apart across their way, so that most straight
# lines from a module to its staging point would strike one. The planner threads each transfer
# between the pillars (OMPL where the straight line is blocked), keeping planning.clearance_m
# from them and from every other body's reserved volume.
format: ftasim/1
description: "Sixteen Tetracopters fly between pillars to assemble themselves into a 2-assembly."

assembly:
  level: 2
  goal: {position_m: [3, 0, 3.5], yaw_deg: 0}

scatter:
  box: {min_m: [-11, -5, 0], max_m: [-5, 5, 0]}
  min_separation_m: 1.0

obstacles:
  - {shape: cylinder, centre_m: [-2.5, -9, 3.5], radius_m: 0.45, height_m: 7}
  - {shape: cylinder, centre_m: [-2.5, -6, 3.5], radius_m: 0.45, height_m: 7}
  - {shape: cylinder, centre_m: [-2.5, -3, 3.5], radius_m: 0.45, height_m: 7}
  - {shape: cylinder, centre_m: [-2.5, 0, 3.5], radius_m: 0.45, height_m: 7}
  - {shape: cylinder, centre_m: [-2.5, 3, 3.5], radius_m: 0.45, height_m: 7}
  - {shape: cylinder, centre_m: [-2.5, 6, 3.5], radius_m: 0.45, height_m: 7}
  - {shape: cylinder, centre_m: [-2.5, 9, 3.5], radius_m: 0.45, height_m: 7}

sim:
  duration_s: 90
