# Th. 3.2.3.2, the milder injury: the right hind leg keeps 40 % of its torque from 10 s.
name: leg_weak
description: The rh leg's torque limit drops to 40 % at 10 s of a flat walk.
seed: 9
duration: 60
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
events:
  - {at: 10.0, kind: leg_injured, leg: rh, mode: weak, factor: 0.4}
success:
  no_fall: {min_base_height: 0.10, max_tilt_deg: 40}
  min_distance: 2.0
  max_heading_drift_deg: 30
