# Four Tetracopters take off from the ground and assemble themselves into a hovering 1-assembly
# at the goal: the planner chooses which module takes which slot, when each flies and along
# which path, and in which order they dock (ftasim plan writes the plan; ftasim run plans and flies).
format: ftasim/1
description: "Four Tetracopters take off from the ground and assemble themselves into a 1-assembly at the goal."

assembly:
  level: 1
  goal: {position_m: [0, 0, 2.5], yaw_deg: 0}

initial:
  - {first_module: free, on_ground: true, position_m: [-2.5, -2.0]}
  - {first_module: free, on_ground: true, position_m: [2.5, -1.5], rpy_deg: [0, 0, 90]}
  - {first_module: free, on_ground: true, position_m: [2.0, 2.5], rpy_deg: [0, 0, -45]}
  - {first_module: free, on_ground: true, position_m: [-2.0, 2.0], rpy_deg: [0, 0, 180]}

sim:
  duration_s: 30
