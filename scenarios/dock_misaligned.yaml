# A docking that fails because it is misaligned: module 1 flies in at 0.1 m/s along a line 5 cm
# beside its slot axis, outside the 3 cm lateral capture envelope, and is never captured.
# (As dock_pair.yaml otherwise.)
format: ftasim/1
description: "Module 1 flies in 5 cm off its slot axis: never captured."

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
      - {t_s: 1, position_m: [-0.615974, 0.677798, 1.333333]}   # the stand-off, 5 cm aside
      - {t_s: 6, position_m: [-0.380272, 0.269550, 1.5]}        # the slot, 5 cm aside

  - level: 0
    first_module: 2
    position_m: [-0.659275, -0.652798, 1.333333]  # stand-off of module 2's slot
  - level: 0
    first_module: 3
    position_m: [-0.282382, 0, 2.399348]          # stand-off of module 3's slot, above

sim:
  duration_s: 20
