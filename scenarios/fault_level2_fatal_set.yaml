# A hovering 2-assembly (64 rotors) loses, at 2 s and known at once, the smallest set of rotors
# that makes its hover impossible: `ftasim analyze faults --level 2` proves 18 the minimum and
# gives this set, the sixteen rotors of its second 1-assembly (modules 4 to 7) and two of module
# 13. The allocator keeps the assembly level (roll and pitch come first) and cannot hold the
# weight: it sinks and crashes. One rotor fewer of the set and it would hover on.
format: ftasim/1
description: 2-assembly losing the analysis's smallest fatal set (18 rotors) at once; it sinks and crashes.

assembly:
  level: 2
  representation: collapsed

initial:
  - level: 2
    position_m: [0, 0, 3]

faults:
  - t_s: 2
    rotors: [16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 53, 55]
    mode: off

sim:
  duration_s: 8
  seed: 1
