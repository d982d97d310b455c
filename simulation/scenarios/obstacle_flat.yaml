# Th. 3.3.6.1: two sudden obstacles put in the robot's way while it walks on flat ground. The
# thesis drops them at time steps 541 and 990 of its ~4.7 ms steps (2.5 s and 4.6 s).
name: obstacle_flat
description: Sudden cuboids 700x230x40 and 300x200x40 mm appear ahead while walking on flat ground.
seed: 5
duration: 40
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
events:
  - {at: 2.5, kind: obstacle_appears, box: cuboid_700x230x40, pose: {x: 0.9, y: 0.0, yaw_deg: 90}}
  - {at: 4.6, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1.7, y: 0.05, yaw_deg: 90}}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 35}
  min_distance: 2.5
  max_heading_drift_deg: 20
