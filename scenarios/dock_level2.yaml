# Sixteen Tetracopters become a hovering 2-assembly (64 rotors): four 1-assemblies form first,
# then three of them fly into their slots around the fourth.
#
# Geometry (r = 0.29951 m, a module's circumradius; p_1..p_4 the tetrahedron's directions): the
# 2-assembly's centre is at (0, 0, 2.5); 1-assembly g (modules 4g .. 4g+3) has its centre at
# that plus 2 r p_{g+1}, and module 4g+k sits at its group's centre plus r p_{k+1}.
# - 0 to 20 s: each group forms as in dock_level1.yaml, group 0 in its final place, groups 1, 2
#   and 3 1.5 m out from their slots along their slot directions: module 4g holds, modules
#   4g+1, 4g+2, 4g+3 fly in from 0.5 m stand-offs in 5 s each, in turn (latches near 6, 13, 20 s).
# - From 22 s, 31 s and 40 s: group 1, 2, 3 (now one body each, following module 4g's script,
#   which names module 4g's position) flies to 0.5 m off its slot in 3 s and in over 5 s
#   (smooth paths: at rest at each waypoint).
#   Group 1 joins group 0 (one port), group 2 the pair (two at once), group 3 the three (three).
# Every waypoint below was computed from the lattice: positions of module centres.
format: ftasim/1
description: "Sixteen Tetracopters form four 1-assemblies, which dock into a hovering 2-assembly."

assembly:
  level: 2

initial:
  - level: 0
    first_module: 0
    position_m: [0.847146, 0, 2.200489]
  - level: 0
    first_module: 1
    position_m: [0.187871, 0.652798, 2.033822]
    path: smooth
    waypoints:
      - {t_s: 1, position_m: [0.187871, 0.652798, 2.033822]}
      - {t_s: 6, position_m: [0.423573, 0.244550, 2.200489]}
  - level: 0
    first_module: 2
    position_m: [0.187871, -0.652798, 2.033822]
    path: smooth
    waypoints:
      - {t_s: 8, position_m: [0.187871, -0.652798, 2.033822]}
      - {t_s: 13, position_m: [0.423573, -0.244550, 2.200489]}
  - level: 0
    first_module: 3
    position_m: [0.564764, 0, 3.099837]
    path: smooth
    waypoints:
      - {t_s: 15, position_m: [0.564764, 0, 3.099837]}
      - {t_s: 20, position_m: [0.564764, 0, 2.599837]}
  - level: 0
    first_module: 4
    position_m: [-0.707107, 1.713845, 1.700489]
    path: smooth
    waypoints:
      - {t_s: 22, position_m: [-0.707107, 1.713845, 1.700489]}
      - {t_s: 25, position_m: [-0.235702, 0.897348, 2.033822]}    # the group at its stand-off
      - {t_s: 30, position_m: [0, 0.489100, 2.200489]}    # the group in its slot
  - level: 0
    first_module: 5
    position_m: [-1.366382, 2.366643, 1.533822]
    path: smooth
    waypoints:
      - {t_s: 1, position_m: [-1.366382, 2.366643, 1.533822]}
      - {t_s: 6, position_m: [-1.130680, 1.958395, 1.700489]}
  - level: 0
    first_module: 6
    position_m: [-1.366382, 1.061047, 1.533822]
    path: smooth
    waypoints:
      - {t_s: 8, position_m: [-1.366382, 1.061047, 1.533822]}
      - {t_s: 13, position_m: [-1.130680, 1.469295, 1.700489]}
  - level: 0
    first_module: 7
    position_m: [-0.989489, 1.713845, 2.599837]
    path: smooth
    waypoints:
      - {t_s: 15, position_m: [-0.989489, 1.713845, 2.599837]}
      - {t_s: 20, position_m: [-0.989489, 1.713845, 2.099837]}
  - level: 0
    first_module: 8
    position_m: [-0.707107, -1.713845, 1.700489]
    path: smooth
    waypoints:
      - {t_s: 31, position_m: [-0.707107, -1.713845, 1.700489]}
      - {t_s: 34, position_m: [-0.235702, -0.897348, 2.033822]}    # the group at its stand-off
      - {t_s: 39, position_m: [0, -0.489100, 2.200489]}    # the group in its slot
  - level: 0
    first_module: 9
    position_m: [-1.366382, -1.061047, 1.533822]
    path: smooth
    waypoints:
      - {t_s: 1, position_m: [-1.366382, -1.061047, 1.533822]}
      - {t_s: 6, position_m: [-1.130680, -1.469295, 1.700489]}
  - level: 0
    first_module: 10
    position_m: [-1.366382, -2.366643, 1.533822]
    path: smooth
    waypoints:
      - {t_s: 8, position_m: [-1.366382, -2.366643, 1.533822]}
      - {t_s: 13, position_m: [-1.130680, -1.958395, 1.700489]}
  - level: 0
    first_module: 11
    position_m: [-0.989489, -1.713845, 2.599837]
    path: smooth
    waypoints:
      - {t_s: 15, position_m: [-0.989489, -1.713845, 2.599837]}
      - {t_s: 20, position_m: [-0.989489, -1.713845, 2.099837]}
  - level: 0
    first_module: 12
    position_m: [0.282382, 0, 4.499186]
    path: smooth
    waypoints:
      - {t_s: 40, position_m: [0.282382, 0, 4.499186]}
      - {t_s: 43, position_m: [0.282382, 0, 3.499186]}    # the group at its stand-off
      - {t_s: 48, position_m: [0.282382, 0, 2.999186]}    # the group in its slot
  - level: 0
    first_module: 13
    position_m: [-0.376893, 0.652798, 4.332519]
    path: smooth
    waypoints:
      - {t_s: 1, position_m: [-0.376893, 0.652798, 4.332519]}
      - {t_s: 6, position_m: [-0.141191, 0.244550, 4.499186]}
  - level: 0
    first_module: 14
    position_m: [-0.376893, -0.652798, 4.332519]
    path: smooth
    waypoints:
      - {t_s: 8, position_m: [-0.376893, -0.652798, 4.332519]}
      - {t_s: 13, position_m: [-0.141191, -0.244550, 4.499186]}
  - level: 0
    first_module: 15
    position_m: [0, 0, 5.398534]
    path: smooth
    waypoints:
      - {t_s: 15, position_m: [0, 0, 5.398534]}
      - {t_s: 20, position_m: [0, 0, 4.898534]}

sim:
  duration_s: 54
