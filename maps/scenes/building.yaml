name: building
description: "Three floors 3 m apart joined by switchback stairs with landings (the paper's Building scene)."
density_per_m2: 400
noise_m: 0.01
slabs:
  - {name: floor0, polygon: [[0, 0], [16, 0], [16, 10], [0, 10]], z_m: 0.0, thickness_m: 0.2}
  - {name: landing0, polygon: [[13.74, 6.2], [15.9, 6.2], [15.9, 9.9], [13.74, 9.9]], z_m: 1.5, thickness_m: 0.2}
  - {name: floor1, polygon: [[0, 0], [16, 0], [16, 6.0], [11.5, 6.0], [11.5, 10], [0, 10]], z_m: 3.0, thickness_m: 0.2}
  - {name: landing1, polygon: [[13.74, 6.2], [15.9, 6.2], [15.9, 9.9], [13.74, 9.9]], z_m: 4.5, thickness_m: 0.2}
  - {name: floor2, polygon: [[0, 0], [16, 0], [16, 6.0], [11.5, 6.0], [11.5, 10], [0, 10]], z_m: 6.0, thickness_m: 0.2}
stairs:
  - {name: flight0a, start: [11.5, 7.2, 0.0], yaw_deg: 0, steps: 9, rise_m: 0.16667, run_m: 0.28, width_m: 1.6}
  - {name: flight0b, start: [13.74, 9.0, 1.5], yaw_deg: 180, steps: 9, rise_m: 0.16667, run_m: 0.28, width_m: 1.6}
  - {name: flight1a, start: [11.5, 7.2, 3.0], yaw_deg: 0, steps: 9, rise_m: 0.16667, run_m: 0.28, width_m: 1.6}
  - {name: flight1b, start: [13.74, 9.0, 4.5], yaw_deg: 180, steps: 9, rise_m: 0.16667, run_m: 0.28, width_m: 1.6}
walls:
  - {name: f0_partition_s, from: [6, 0], to: [6, 4], z_m: 0.0, height_m: 2.5}
  - {name: f0_partition_n, from: [6, 5.2], to: [6, 10], z_m: 0.0, height_m: 2.5}
  - {name: f1_partition_s, from: [6, 0], to: [6, 2], z_m: 3.0, height_m: 2.5}
  - {name: f1_partition_n, from: [6, 3.2], to: [6, 10], z_m: 3.0, height_m: 2.5}
  - {name: f2_partition, from: [0, 5], to: [4, 5], z_m: 6.0, height_m: 2.5}
queries:
  - {name: ground_to_top, start: [2, 2, 0, 0], goal: [2, 8, 6, 180]}
  - {name: top_to_ground, start: [8, 2, 6, 0], goal: [3, 8, 0, 90]}
