# Walking down a 20 deg slope (Th. 3.3.6.2): the ground falls along +x.
name: downhill_20deg
description: Walk down a 20 deg slope for 60 s.
seed: 3
duration: 60
world: {kind: slope, angle_deg: -20}
start: {x: 0, y: 0, yaw_deg: 0}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 45}
  min_distance: 2.0
  max_heading_drift_deg: 20
