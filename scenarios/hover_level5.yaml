# A rigid 5-assembly (1024 Tetracopters, 4096 rotors) holding a hover at 8 m: the largest
# assembly of the paper's fractal, collapsed into one body.
format: ftasim/1
name: hover_level5
description: Rigid 5-assembly (4096 rotors), collapsed, hovering at 8 m for 5 s.
assembly:
  level: 5                   # 4^5 = 1024 modules; edge 32 x 0.4891 m = 15.7 m
  representation: collapsed
initial:
  - level: 5
    first_module: 0
    position_m: [0, 0, 8.0]  # centroid; the base is 3.2 m below it (a quarter of the height)
sim:
  duration_s: 5
