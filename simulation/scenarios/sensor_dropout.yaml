# Fault injection: the ToF head and then one LRF deliver nothing for a while during a flat walk
# with a sudden obstacle; the stack must degrade gracefully (health warnings, no fall).
name: sensor_dropout
description: ToF head blind 8-10 s, left LRF blind 12-17 s, one ToF sensor blind 20-25 s.
seed: 10
duration: 40
world: {kind: flat}
start: {x: 0, y: 0, yaw_deg: 0}
events:
  - {at: 8.0, kind: sensor_dropout, sensor: tof, duration: 2.0}
  - {at: 12.0, kind: sensor_dropout, sensor: lrf_left, duration: 5.0}
  - {at: 20.0, kind: sensor_dropout, sensor: tof_1, duration: 5.0}
  - {at: 9.0, kind: obstacle_appears, box: cuboid_200x100x50, pose: {x: 1.6, y: 0.0, yaw_deg: 90}}
success:
  no_fall: {min_base_height: 0.12, max_tilt_deg: 35}
  min_distance: 2.0
