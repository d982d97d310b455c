# Th. 3.2.3.2: the left foreleg's actuators go limp while walking; the nociceptor signal and the
# CPG's adaptation must keep the robot walking on three legs.
name: leg_injury
description: The lf leg goes limp at 10 s of a flat walk.
seed: 8
duration: 60
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
events:
  - {at: 10.0, kind: leg_injured, leg: lf, mode: limp}
success:
  no_fall: {min_base_height: 0.08}
  min_distance: 1.5
  max_heading_drift_deg: 45
