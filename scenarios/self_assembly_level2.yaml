# Sixteen Tetracopters resting on a 10 m x 10 m field (open sky) take off and assemble themselves into
# a hovering 2-assembly at the goal: four 1-assemblies form at once, three of them away from the
# goal, then fly in and dock onto the fourth. The positions and headings were drawn once (uniform,
# at least 1 m apart) and are written out here. The planner decides the rest (ftasim plan).
format: ftasim/1
description: "Sixteen Tetracopters scattered on a 10 m field assemble themselves into a 2-assembly."

assembly:
  level: 2
  goal: {position_m: [0, 0, 3.5], yaw_deg: 0}

initial:
  - {first_module: free, on_ground: true, position_m: [-2.620, 0.442], rpy_deg: [0, 0, 2.6]}
  - {first_module: free, on_ground: true, position_m: [-1.300, 1.039], rpy_deg: [0, 0, -41.1]}
  - {first_module: free, on_ground: true, position_m: [1.257, -4.345], rpy_deg: [0, 0, -53.7]}
  - {first_module: free, on_ground: true, position_m: [-4.868, 3.375], rpy_deg: [0, 0, 30.6]}
  - {first_module: free, on_ground: true, position_m: [-2.406, -2.657], rpy_deg: [0, 0, 30.3]}
  - {first_module: free, on_ground: true, position_m: [4.956, -0.297], rpy_deg: [0, 0, 145.5]}
  - {first_module: free, on_ground: true, position_m: [3.365, -0.236], rpy_deg: [0, 0, 65.5]}
  - {first_module: free, on_ground: true, position_m: [1.349, 3.680], rpy_deg: [0, 0, 154.4]}
  - {first_module: free, on_ground: true, position_m: [0.232, 2.413], rpy_deg: [0, 0, 128.3]}
  - {first_module: free, on_ground: true, position_m: [2.582, 0.911], rpy_deg: [0, 0, 176.8]}
  - {first_module: free, on_ground: true, position_m: [-1.987, -4.690], rpy_deg: [0, 0, 61.7]}
  - {first_module: free, on_ground: true, position_m: [-1.050, 3.009], rpy_deg: [0, 0, -121.3]}
  - {first_module: free, on_ground: true, position_m: [-0.554, 4.356], rpy_deg: [0, 0, 129.8]}
  - {first_module: free, on_ground: true, position_m: [3.789, -4.025], rpy_deg: [0, 0, 167.3]}
  - {first_module: free, on_ground: true, position_m: [-3.640, -2.830], rpy_deg: [0, 0, 145.7]}
  - {first_module: free, on_ground: true, position_m: [1.266, -1.990], rpy_deg: [0, 0, 24.9]}

sim:
  duration_s: 40
