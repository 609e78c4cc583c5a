name: multilayer
description: "Three levels 3 m apart on 25 x 25 m, two ramps and two stairs, four routes to the top (the paper's Multi-layer benchmark)."
density_per_m2: 400
noise_m: 0.01
slabs:
  - {name: level0, polygon: [[0, 0], [25, 0], [25, 25], [0, 25]], z_m: 0.0, thickness_m: 0.2}
  - {name: level1, polygon: [[0, 13], [25, 13], [25, 25], [0, 25]], z_m: 3.0, thickness_m: 0.3}
  - {name: level2, polygon: [[13, 19], [25, 19], [25, 25], [13, 25]], z_m: 6.0, thickness_m: 0.3}
ramps:
  - {name: ramp0, start: [3, 1.5, 0], yaw_deg: 90, run_m: 11.5, rise_m: 3, width_m: 2.5}
  - {name: ramp1, start: [1.5, 21, 3], yaw_deg: 0, run_m: 11.5, rise_m: 3, width_m: 2.5}
stairs:
  - {name: stair0, start: [20, 8.24, 0], yaw_deg: 90, steps: 18, rise_m: 0.16667, run_m: 0.28, width_m: 1.6}
  - {name: stair1, start: [19, 14.24, 3], yaw_deg: 90, steps: 18, rise_m: 0.16667, run_m: 0.28, width_m: 1.6}
walls:
  - {name: level2_wall, from: [16, 22.5], to: [22, 22.5], z_m: 6.0, height_m: 1.0, thickness_m: 0.2}
  - {name: level0_wall, from: [8, 4], to: [14, 4], z_m: 0.0, height_m: 2.0, thickness_m: 0.2}
boxes:
  - {name: pillar_a, min: [7, 16, -0.05], max: [7.5, 16.5, 2.7]}
  - {name: pillar_b, min: [14, 16, -0.05], max: [14.5, 16.5, 2.7]}
  - {name: pillar_c, min: [16, 20, 2.95], max: [16.5, 20.5, 5.7]}
queries:
  - {name: low_to_high, start: [10, 5, 0, 90], goal: [22, 23.5, 6, 0]}
  - {name: ground_to_mid, start: [12, 2, 0, 0], goal: [8, 18, 3, 180]}
