# A hovering 1-assembly loses all four rotors of module 1 at 2 s, the controller knowing at
# once: the smallest set that makes hover impossible (`ftasim analyze faults --level 1` gives
# it, with 4 as the proven minimum). The twelve rotors left cannot balance the yaw torque while
# they hold the weight level: the allocator keeps roll, pitch and thrust and gives up yaw, so
# the assembly stays level near its altitude and spins up about its vertical axis
# (summary.json's max_yaw_rate_deg_s). docs/faults.md, "Flight agrees with the analysis".
format: ftasim/1
description: 1-assembly losing module 1's four rotors (the smallest fatal set), detected at once; it spins up in yaw.

assembly:
  level: 1
  representation: collapsed

initial:
  - level: 1
    position_m: [0, 0, 3]

faults:
  - t_s: 2
    module: 1
    mode: off

sim:
  duration_s: 6
  seed: 1
