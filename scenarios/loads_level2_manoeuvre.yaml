# A 2-assembly (16 Tetracopters) carrying 10 kg at its top vertex flies a sidestep with a yaw turn
# and back, with the latch loads recorded: what each latch carries in flight, against the static
# top case and the members' buckling load (docs/structure.md, latch loads in flight).
format: ftasim/1
description: Rigid 2-assembly with 10 kg at the top vertex, a 2 m sidestep with a 20 deg yaw turn in 3 s and back, latch loads recorded.

assembly:
  level: 2                 # 16 modules, 12.2 kg with latch hardware; 22.2 kg with the payload

initial:
  - level: 2
    first_module: 0
    position_m: [0, 0, 3.0]
    path: smooth           # minimum-jerk between waypoints: the manoeuvre a pilot would fly
    waypoints:
      - {t_s: 1, position_m: [0, 0, 3.0], yaw_deg: 0}
      - {t_s: 4, position_m: [2, 0, 3.5], yaw_deg: 20}   # in 3 s: sideways, up and turning at once
      - {t_s: 7, position_m: [0, 0, 3.0], yaw_deg: 0}    # and back in 3 s

payloads:
  - name: payload          # module 15 = digits 3 3: the top module of the top sub-assembly
    mass_kg: 10.0
    module: 15
    vertex: p4             # the apex of the whole 2-assembly

sim:
  duration_s: 10

outputs:
  latch_loads: true
