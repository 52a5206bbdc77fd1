# Two Tetracopters dock at one port: module 1 flies into its slot beside module 0.
#
# The target is a 1-assembly (modules 0..3). Module 0 holds its place at (0, 0, 1.5); module 1's
# slot is beside it, the two sharing a vertex: its centre at module 0's plus r (p_2 - p_1), with
# r = 0.29951 m the module's circumradius (the 1-assembly's centre is at module 0's minus r p_1).
# Module 1 starts 0.5 m out along its slot direction p_2 and flies in along it (a smooth path
# from 1 s to 6 s: 0.1 m/s on average, at rest at both ends), is captured within 3 cm, pulled
# in, latched, and the two fly on as one body under one controller, holding module 0's point. Modules 2 and 3 (every module of
# the target flies) wait at their stand-off points, 0.5 m out from their slots.
format: ftasim/1
description: "Two Tetracopters, one port: module 1 flies into its slot beside module 0, latches, and the pair hovers."

assembly:
  level: 1                  # the target: modules 0..3, each with latch hardware

initial:
  - level: 0
    first_module: 0
    position_m: [0, 0, 1.5]
  - level: 0
    first_module: 1
    position_m: [-0.659275, 0.652798, 1.333333]   # the slot + 0.5 m along p_2
    path: smooth
    waypoints:
      - {t_s: 1, position_m: [-0.659275, 0.652798, 1.333333]}
      - {t_s: 6, position_m: [-0.423573, 0.244550, 1.5]}   # the slot

  - level: 0
    first_module: 2
    position_m: [-0.659275, -0.652798, 1.333333]  # stand-off of module 2's slot
  - level: 0
    first_module: 3
    position_m: [-0.282382, 0, 2.399348]          # stand-off of module 3's slot, above

sim:
  duration_s: 12
