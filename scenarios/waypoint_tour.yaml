# One Tetracopter (level 0) flying to the four corners of a 2 m square at 1.5 m, turning at each.
#
# In position guidance the controller tracks each waypoint's position_m (the geometric centre)
# and yaw_deg (heading, degrees counter-clockwise from +x seen from above). Each waypoint holds
# from its t_s until the next one: a step of the reference, not an interpolation, so each leg
# is flown as a step response. Before the first waypoint the body holds its start position.
format: ftasim/1
description: A Tetracopter visiting the corners of a 2 m square at 1.5 m with a yaw change at each, 23 s.

assembly:
  level: 0

initial:
  - level: 0
    first_module: 0
    position_m: [0, 0, 1.5]         # the square's centre
    guidance: position
    waypoints:
      - {t_s: 1,  position_m: [1, -1, 1.5],  yaw_deg: 0}
      - {t_s: 5,  position_m: [1, 1, 1.5],   yaw_deg: 90}
      - {t_s: 9,  position_m: [-1, 1, 1.5],  yaw_deg: 180}
      - {t_s: 13, position_m: [-1, -1, 1.5], yaw_deg: 270}
      - {t_s: 17, position_m: [0, 0, 1.5],   yaw_deg: 360}   # back to the centre, facing +x again

sim:
  duration_s: 23                  # 6 s at the centre: the last leg settles
