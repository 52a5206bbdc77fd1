# One Tetracopter (a lone module, level 0, 4 rotors) at rest 1 m above the ground.
format: ftasim/1
description: A single Tetracopter (level 0) hovering at 1 m.

assembly:
  level: 0                 # one module; its latch hardware is off (latch mode auto)

initial:
  - level: 0
    first_module: 0        # the only module
    position_m: [0, 0, 1.0]

sim:
  duration_s: 10
