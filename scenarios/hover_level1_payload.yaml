# A 1-assembly (4 Tetracopters, 16 rotors) carrying a 1 kg payload fixed at its top vertex,
# collapsed into one rigid body (the payload is a point mass of that body).
format: ftasim/1
description: Rigid 1-assembly, collapsed, 1 kg payload at the top vertex (p4 of module 3).

assembly:
  level: 1                 # 4^1 = 4 modules, 3.1 kg without payload
  representation: collapsed

initial:
  - level: 1               # already assembled: one body of modules 0..3
    first_module: 0
    position_m: [0, 0, 1.5]  # centroid; edge 0.98 m, height 0.80 m: the base is 1.3 m up

payloads:
  # Module ids are base-4 digits, digit 3 = the module in direction p4 (the top). Module 3 is
  # the top module, whose vertex p4 is the apex of the whole 1-assembly.
  - name: apex_box
    mass_kg: 1.0
    module: 3
    vertex: p4

sim:
  duration_s: 10
