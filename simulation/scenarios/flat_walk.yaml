# Straight walk on flat ground: the sanity check of the gait, its speed and its heading.
name: flat_walk
description: Walk forward on flat ground for 60 s, keeping the heading.
seed: 1
duration: 60
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 30}
  min_distance: 3.0
  max_heading_drift_deg: 15
