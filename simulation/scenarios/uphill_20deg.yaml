# Walking up the steepest slope of Th. 3.3.6.2 (20 deg).
name: uphill_20deg
description: Walk up a 20 deg slope for 60 s.
seed: 2
duration: 60
world: {kind: slope, angle_deg: 20, mu_static: 0.9, mu_dynamic: 0.7}
start: {x: 0, y: 0, yaw_deg: 0}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 45}
  min_distance: 2.0
  max_heading_drift_deg: 20
