# Rough terrain: a seeded height field of summed smooth octaves, 4 cm at most.
name: rough_terrain
description: Walk 60 s across rough ground (4 cm amplitude, features about 1.2 m).
seed: 4
duration: 60
world:
  kind: rough
  seed: 7
  amplitude: 0.04
  size: 12
  resolution: 0.05
  wavelength: 1.2
  octaves: 4
start: {x: 0, y: 0, yaw_deg: 0}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 40}
  min_distance: 2.5
  max_heading_drift_deg: 25
