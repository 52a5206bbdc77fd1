# A capture that times out and is retried: module 1's script stops 2 cm short of its slot
# (inside the capture envelope, outside the latch gate) and the pull is made too weak to close
# the gap (docking.pull_force_N 0.0001 N), with a 1 s timeout. Expected events: capture, release
# ("timeout"), backed_off (at the 0.5 m stand-off), then the retry: it flies from the stand-off
# to the slot itself at docking.approach_speed_m_s (0.1 m/s), is captured again, and its own
# approach (not the weak pull) carries the module into the latch gate, so the retry latches.
# (dock_retry.yaml retries after the script corrects its target. As dock_pair.yaml otherwise.)
format: ftasim/1
description: "A capture that cannot close: released on timeout, backed off, retried."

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

  - level: 0
    first_module: 2
    position_m: [-0.659275, -0.652798, 1.333333]  # stand-off of module 2's slot
  - level: 0
    first_module: 3
    position_m: [-0.282382, 0, 2.399348]          # stand-off of module 3's slot, above

docking:
  pull_force_N: 0.0001
  capture_timeout_s: 1

sim:
  duration_s: 15.5
