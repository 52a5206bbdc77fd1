# A 1-assembly (four docked Tetracopters, 16 rotors) that takes off from the ground, flies a tour
# of a 3 m square at 2 m and lands on a pad 1.5 m from where it started.
#
# `on_ground: true` puts the body on the ground, its rotors idling: position_m gives x and y only.
# It idles until its reference rises above where it rests; the smooth path then lifts it off
# (event took_off). The last waypoint has `land: true`: from its t_s the reference descends from
# there at half of sim.landing_speed_m_s (0.25 m/s), and once the body touches down gently and
# level (event landed) its rotors idle again. summary.json counts it in bodies_landed.
format: ftasim/1
description: A 1-assembly takes off, flies a 3 m square at 2 m and lands on a pad, 40 s.

assembly:
  level: 1

initial:
  - level: 1
    position_m: [0, 0]              # on the ground: the height is where its lowest corner touches
    on_ground: true
    path: smooth                    # minimum-jerk legs: no overshoot at the corners or the pad
    waypoints:
      - {t_s: 4,  position_m: [0, 0, 2]}                  # climb
      - {t_s: 9,  position_m: [1.5, -1.5, 2], yaw_deg: 0}
      - {t_s: 14, position_m: [1.5, 1.5, 2],  yaw_deg: 90}
      - {t_s: 19, position_m: [-1.5, 1.5, 2], yaw_deg: 180}
      - {t_s: 24, position_m: [-1.5, 0, 2],   yaw_deg: 180}  # above the pad
      - {t_s: 27, position_m: [-1.5, 0, 2],   yaw_deg: 180, land: true}

sim:
  duration_s: 40                    # the descent takes about 7 s; the rest is on the pad
