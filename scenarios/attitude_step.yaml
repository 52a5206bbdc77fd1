# One Tetracopter (level 0) at 1.5 m answering a 10 degree roll step: the attitude response.
#
# In attitude guidance the controller tracks each waypoint's rpy_deg while holding the altitude
# of its position_m (left out here, so the body's own [0, 0, 1.5]); x and y are not held, so the
# body drifts sideways while it is rolled. Each waypoint holds from its t_s until the next one:
# a step, not a ramp. Before the first waypoint, and without any, the body holds its start.
format: ftasim/1
description: A Tetracopter at 1.5 m in attitude guidance, a 10 deg roll step at t = 2 s, back to level at t = 4 s.

assembly:
  level: 0

initial:
  - level: 0
    first_module: 0
    position_m: [0, 0, 1.5]
    guidance: attitude
    waypoints:
      - {t_s: 0, rpy_deg: [0, 0, 0]}    # level
      - {t_s: 2, rpy_deg: [10, 0, 0]}   # the step: roll 10 degrees
      - {t_s: 4, rpy_deg: [0, 0, 0]}    # and back to level

sim:
  duration_s: 6
