# A failed capture, then a retry that latches: module 1's script first stops 2 cm short of its
# slot with a pull too weak to close the gap (docking.pull_force_N 0.0001 N), so the
# capture is released on timeout and the module backs off to its stand-off; from 12 s to 14 s its
# script moves its target onto the slot itself, and the retry (flown in at 0.1 m/s from the
# stand-off) is captured and latched: capture, release, backed_off, capture, latch, merge.
# (As dock_pair.yaml otherwise.)
format: ftasim/1
description: "A capture that cannot close is released, the body backs off, its script corrects the target, and the retry latches."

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
      - {t_s: 6, position_m: [-0.433001, 0.260880, 1.493333]}   # 2 cm short of the slot
      - {t_s: 12, position_m: [-0.433001, 0.260880, 1.493333]}  # ... held there
      - {t_s: 14, position_m: [-0.423573, 0.244550, 1.5]}       # then the slot itself

  - level: 0
    first_module: 2
    position_m: [-0.659275, -0.652798, 1.333333]  # stand-off of module 2's slot
  - level: 0
    first_module: 3
    position_m: [-0.282382, 0, 2.399348]          # stand-off of module 3's slot, above

docking:
  pull_force_N: 0.0001
  capture_timeout_s: 3

sim:
  duration_s: 24
