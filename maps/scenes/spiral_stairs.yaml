name: spiral_stairs
description: "Nine stair flights joined by landings spiral up to a second floor with two narrow doorways, one blocked (the paper's real experiment)."
density_per_m2: 400
noise_m: 0.01
slabs:
  - {name: ground, polygon: [[-8, -8], [0.8, -8], [0.8, 0.8], [-8, 0.8]], z_m: 0.0, thickness_m: 0.2}
  - {name: landing1, polygon: [[1.7, -0.8], [3.3, -0.8], [3.3, 0.8], [1.7, 0.8]], z_m: 0.6, thickness_m: 0.2}
  - {name: landing2, polygon: [[1.7, 1.7], [3.3, 1.7], [3.3, 3.3], [1.7, 3.3]], z_m: 1.2, thickness_m: 0.2}
  - {name: landing3, polygon: [[-0.8, 1.7], [0.8, 1.7], [0.8, 3.3], [-0.8, 3.3]], z_m: 1.8, thickness_m: 0.2}
  - {name: landing4, polygon: [[-0.8, -0.8], [0.8, -0.8], [0.8, 0.8], [-0.8, 0.8]], z_m: 2.4, thickness_m: 0.2}
  - {name: landing5, polygon: [[1.7, -0.8], [3.3, -0.8], [3.3, 0.8], [1.7, 0.8]], z_m: 3, thickness_m: 0.2}
  - {name: landing6, polygon: [[1.7, 1.7], [3.3, 1.7], [3.3, 3.3], [1.7, 3.3]], z_m: 3.6, thickness_m: 0.2}
  - {name: landing7, polygon: [[-0.8, 1.7], [0.8, 1.7], [0.8, 3.3], [-0.8, 3.3]], z_m: 4.2, thickness_m: 0.2}
  - {name: landing8, polygon: [[-0.8, -0.8], [0.8, -0.8], [0.8, 0.8], [-0.8, 0.8]], z_m: 4.8, thickness_m: 0.2}
  - {name: second_floor, polygon: [[1.7, -0.8], [14, -0.8], [14, 8], [1.7, 8]], z_m: 5.4, thickness_m: 0.2}
stairs:
  - {name: flight0, start: [0.8, 0, 0], yaw_deg: 0, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
  - {name: flight1, start: [2.5, 0.8, 0.6], yaw_deg: 90, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
  - {name: flight2, start: [1.7, 2.5, 1.2], yaw_deg: 180, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
  - {name: flight3, start: [0, 1.7, 1.8], yaw_deg: 270, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
  - {name: flight4, start: [0.8, 0, 2.4], yaw_deg: 0, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
  - {name: flight5, start: [2.5, 0.8, 3], yaw_deg: 90, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
  - {name: flight6, start: [1.7, 2.5, 3.6], yaw_deg: 180, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
  - {name: flight7, start: [0, 1.7, 4.2], yaw_deg: 270, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
  - {name: flight8, start: [0.8, 0, 4.8], yaw_deg: 0, steps: 4, rise_m: 0.15, run_m: 0.3, width_m: 1.6}
walls:
  - {name: door_wall_s, from: [7, -0.8], to: [7, 1.0], z_m: 5.4, height_m: 2.2}
  - {name: door_wall_m, from: [7, 2.2], to: [7, 5.0], z_m: 5.4, height_m: 2.2}
  - {name: door_wall_n, from: [7, 6.2], to: [7, 8], z_m: 5.4, height_m: 2.2}
boxes:
  - {name: core, min: [0.95, 0.95, -0.05], max: [1.55, 1.55, 5.3]}
  - {name: doorway_block, min: [6.7, 1.0, 5.35], max: [7.3, 2.2, 6.2]}
queries:
  - {name: spiral_up, start: [-4, 0, 0, 0], goal: [12, 4, 5.4, 0]}
  - {name: spiral_down, start: [10, 6, 5.4, 180], goal: [-5, -4, 0, 180]}
