# Four Tetracopters become a hovering 1-assembly (16 rotors): modules 1, 2 and 3 fly into their
# slots around module 0 one after another.
#
# Slots (the 1-assembly's centre C = module 0's centre - r p_1, r = 0.29951 m): module i sits at
# C + r p_{i+1}. Each arriving module starts at its stand-off point, 0.5 m out along its slot
# direction p_{i+1}, and flies straight in, 0.5 m in 5 s (a smooth path: 0.1 m/s on average, at rest
# at both ends). Module 1 joins
# module 0 (one port), module 2 then joins the pair (two ports at once), module 3 comes down from
# above into the last slot (three ports at once). Each latch merges the bodies into one, which
# holds module 0's point under one controller with the rotors of all its modules.
format: ftasim/1
description: "Four Tetracopters dock into a 1-assembly: modules 1, 2, 3 fly into their slots around module 0 in turn."

assembly:
  level: 1

initial:
  - level: 0
    first_module: 0
    position_m: [0, 0, 1.5]
  - level: 0
    first_module: 1
    position_m: [-0.659275, 0.652798, 1.333333]    # stand-off: slot + 0.5 m along p_2
    path: smooth
    waypoints:
      - {t_s: 1, position_m: [-0.659275, 0.652798, 1.333333]}
      - {t_s: 6, position_m: [-0.423573, 0.244550, 1.5]}       # slot
  - level: 0
    first_module: 2
    position_m: [-0.659275, -0.652798, 1.333333]   # stand-off along p_3
    path: smooth
    waypoints:
      - {t_s: 8, position_m: [-0.659275, -0.652798, 1.333333]}
      - {t_s: 13, position_m: [-0.423573, -0.244550, 1.5]}     # slot
  - level: 0
    first_module: 3
    position_m: [-0.282382, 0, 2.399348]           # stand-off along p_4, above
    path: smooth
    waypoints:
      - {t_s: 15, position_m: [-0.282382, 0, 2.399348]}
      - {t_s: 20, position_m: [-0.282382, 0, 1.899348]}         # slot

sim:
  duration_s: 26
