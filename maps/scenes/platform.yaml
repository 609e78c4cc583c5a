name: platform
description: "Two storeys: a wall splits the ground, passed only over a raised platform (the paper's Platform scene)."
density_per_m2: 400
noise_m: 0.01
slabs:
  - {name: ground, polygon: [[0, 0], [30, 0], [30, 12], [0, 12]], z_m: 0.0, thickness_m: 0.2}
  - {name: platform, polygon: [[12, 2], [18, 2], [18, 8], [12, 8]], z_m: 1.6, thickness_m: 0.2}
ramps:
  - {name: ramp, start: [4.5, 5, 0], yaw_deg: 0, run_m: 7.5, rise_m: 1.6, width_m: 2.0}
stairs:
  # Ascends towards -x and ends on the platform's east edge (x = 18).
  - {name: stair, start: [20.7, 5, 0], yaw_deg: 180, steps: 10, rise_m: 0.16, run_m: 0.3, width_m: 1.6}
walls:
  - {name: divider, from: [15, 0], to: [15, 12], z_m: 0.0, height_m: 1.4, thickness_m: 0.3}
boxes:
  - {name: low_beam, min: [6, 9, 0.35], max: [6.3, 12, 0.6]}
  - {name: crate, min: [24, 8, -0.05], max: [24.8, 9, 1.2]}
queries:
  - {name: across_wall, start: [2, 5, 0, 0], goal: [28, 5, 0, 0]}
  - {name: onto_platform, start: [27, 10, 0, 180], goal: [14, 4, 1.6, 90]}
