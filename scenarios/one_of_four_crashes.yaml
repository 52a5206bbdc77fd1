# Four free Tetracopters hovering 3 m apart; at 2 s the third one is sent below the ground and hits
# it at about 3 m/s. It crashes alone: event crashed, its rotors stop and it lies where it fell,
# while the other three hold their positions to the end. The run's status is "crashed" (a body
# crashed) and summary.json counts bodies_crashed: 1. With `sim.stop_on_crash: true` the run
# would end at the crash instead.
format: ftasim/1
description: Four Tetracopters hover; one dives into the ground and crashes, the others fly on, 8 s.

assembly:
  level: 1                          # four modules; they are too far apart to dock

initial:
  - {level: 0, first_module: 0, position_m: [0, 0, 2]}
  - {level: 0, first_module: 1, position_m: [3, 0, 2]}
  - level: 0
    first_module: 2
    position_m: [6, 0, 2]
    waypoints:
      - {t_s: 2, position_m: [6, 0, -4]}   # a step 6 m down, 2 m of it below the ground
  - {level: 0, first_module: 3, position_m: [9, 0, 2]}

sim:
  duration_s: 8
