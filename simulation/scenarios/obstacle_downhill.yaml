# Th. 3.3.6.2: the third, fourth and fifth sudden obstacles appear during downhill walking.
name: obstacle_downhill
description: Cuboids 500x140x45, 200x100x50 and 600x200x45 mm appear ahead while walking down 20 deg.
seed: 7
duration: 50
world: {kind: slope, angle_deg: -20}
start: {x: 0, y: 0, yaw_deg: 0}
events:
  - {at: 3.0, kind: obstacle_appears, box: cuboid_500x140x45, pose: {x: 0.9, y: 0.0, yaw_deg: 90}}
  - {at: 7.0, kind: obstacle_appears, box: cuboid_200x100x50, pose: {x: 1.5, y: 0.08, yaw_deg: 90}}
  - {at: 11.0, kind: obstacle_appears, box: cuboid_600x200x45, pose: {x: 2.2, y: 0.0, yaw_deg: 90}}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 45}
  min_distance: 2.5
  max_heading_drift_deg: 20
