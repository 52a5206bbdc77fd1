# A 2-assembly (16 Tetracopters, 64 rotors) carrying a 2 kg payload fixed at its top vertex,
# simulated as one multibody of fixed links (the joint structure is kept, so loads can be computed).
format: ftasim/1
description: Rigid 2-assembly, links representation, 2 kg payload at the top vertex (p4 of module 15).

assembly:
  level: 2                 # 4^2 = 16 modules, about 11.9 kg without payload
  representation: links

initial:
  - level: 2               # already assembled: one body of modules 0..15
    first_module: 0
    position_m: [0, 0, 2.0]  # centroid; edge 1.96 m, height 1.60 m: the base is 1.6 m up

payloads:
  # Module ids are base-4 digits, the top level most significant, digit 3 = the sub-assembly
  # in direction p4 (the top). Module 15 = digits 3 3 (3*4 + 3): the top module of the top
  # sub-assembly, whose vertex p4 is the apex of the whole 2-assembly.
  - name: apex_box
    mass_kg: 2.0
    module: 15
    vertex: p4

sim:
  duration_s: 10
