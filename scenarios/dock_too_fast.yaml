# A docking that fails because it arrives too fast: module 1 is scripted 20 cm past its slot
# (into module 0) at 0.7 m/s and back out. Faster than the capture envelope's 0.15 m/s closing
# speed, it is not captured: the two free bodies collide, it bounces off, and no latch follows.
# (As dock_pair.yaml otherwise; modules 2 and 3 wait at their stand-off points.)
format: ftasim/1
description: "Module 1 runs into module 0 at 0.7 m/s: no capture, a bounce, no latch."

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
      - {t_s: 2, position_m: [-0.329292, 0.081251, 1.566667]}   # 20 cm past the slot
      - {t_s: 3, position_m: [-0.659275, 0.652798, 1.333333]}   # and back to the stand-off

  - level: 0
    first_module: 2
    position_m: [-0.659275, -0.652798, 1.333333]  # stand-off of module 2's slot
  - level: 0
    first_module: 3
    position_m: [-0.282382, 0, 2.399348]          # stand-off of module 3's slot, above

sim:
  duration_s: 20
