# Th. 3.3.6.2: the first and second sudden obstacles appear during uphill walking (20 deg).
name: obstacle_uphill
description: Cuboids 700x230x40 and 300x200x40 mm appear ahead while walking up 20 deg.
seed: 6
duration: 50
world: {kind: slope, angle_deg: 20}
start: {x: 0, y: 0, yaw_deg: 0}
events:
  - {at: 3.0, kind: obstacle_appears, box: cuboid_700x230x40, pose: {x: 0.9, y: 0.0, yaw_deg: 90}}
  - {at: 8.0, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1.6, y: 0.0, yaw_deg: 90}}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 45}
  min_distance: 2.0
  max_heading_drift_deg: 20
