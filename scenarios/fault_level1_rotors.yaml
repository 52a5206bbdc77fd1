# A hovering 1-assembly (16 rotors) loses rotors in flight: one stops at 2 s and the controller
# learns of it 0.2 s later; at 5 s a rotor drawn with the seed sticks at its speed, a fault the
# controller never learns of; at 7 s module 3's rotors fall to 60 % of their thrust, known at
# once. Each is within what 16 rotors can carry (ftasim analyze hover), so the assembly holds
# its hover, a little off where each fault first strikes.
format: ftasim/1
description: 1-assembly hovering through three rotor faults (off then detected, stuck undetected, degraded).

assembly:
  level: 1
  representation: collapsed

initial:
  - level: 1
    position_m: [0, 0, 2]

faults:
  - t_s: 2
    rotors: [5]            # module 1, rotor 1
    mode: off
    detection: delayed
    delay_s: 0.2
  - t_s: 5
    random: 1              # one rotor, drawn from the seed
    mode: stuck            # at the speed it has then
    detection: never
  - t_s: 7
    module: 3              # all four of the top module
    mode: degraded
    factor: 0.6

sim:
  duration_s: 10
  seed: 7
