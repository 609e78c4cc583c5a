name: planes
description: "Two layers joined by a ramp and two stairs, with 2 cm noise (the paper's Planes scene)."
density_per_m2: 400
noise_m: 0.02
slabs:
  - {name: ground, polygon: [[0, 0], [14, 0], [14, 14], [0, 14]], z_m: 0.0, thickness_m: 0.2}
  # The upper layer is a solid block from the ground's underside to 1.5 m.
  - {name: upper, polygon: [[14, 0], [24, 0], [24, 14], [14, 14]], z_m: 1.5, thickness_m: 1.7}
ramps:
  - {name: ramp, start: [7, 3, 0], yaw_deg: 0, run_m: 7, rise_m: 1.5, width_m: 2.4}
stairs:
  - {name: stair_a, start: [11.6, 7, 0], yaw_deg: 0, steps: 9, rise_m: 0.16667, run_m: 0.3, width_m: 1.6}
  - {name: stair_b, start: [11.6, 11, 0], yaw_deg: 0, steps: 9, rise_m: 0.16667, run_m: 0.3, width_m: 1.6}
walls:
  - {name: upper_wall, from: [20, 0], to: [20, 8], z_m: 1.5, height_m: 1.2, thickness_m: 0.2}
boxes:
  - {name: crate, min: [4, 6, -0.05], max: [4.8, 7, 1.0]}
queries:
  - {name: ground_to_upper, start: [2, 2, 0, 0], goal: [22, 12, 1.5, 90]}
  - {name: stairs_up, start: [2, 12, 0, 0], goal: [17, 10, 1.5, 0]}
