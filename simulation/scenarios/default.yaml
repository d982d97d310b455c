# The main job (SPEC §10): walk across rough ground; a sudden obstacle (Th. 3.3.6) appears in the
# path, 1.4 m ahead of the robot wherever it walks then; then a planned route around a barrier
# to a goal.
name: default
description: >-
  Rough ground (3 cm, seeded), a 300x200x40 mm cuboid appearing 1.4 m ahead of the robot, across
  its heading, at 6 s, a wall between the start and the goal that the planner must route around,
  goal 7 m ahead.
seed: 42
duration: 150
control_period: 0.005
world:
  kind: rough
  amplitude: 0.03
  size: 16
  center_x: 5
  wavelength: 1.2
  flat_radius: 0.6
  boxes:
    # A barrier across the direct line to the goal: the way round is south of it (y < -1.3).
    - {box: {name: barrier, size: [0.25, 3.0, 0.6]}, pose: {x: 4.0, y: 0.2}}
    - {box: {name: barrier_north, size: [2.0, 0.25, 0.6]}, pose: {x: 3.0, y: 1.6}}
start: {x: 0, y: 0, yaw_deg: 0}
goal: {x: 7.0, y: 0.0, tolerance: 0.35}
events:
  - {at: 6.0, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1.4, y: 0.0, yaw_deg: 90}, relative_to: robot}
success:
  reach_goal: true
  max_time_to_goal: 150
  no_fall: {min_base_height: 0.12, max_tilt_deg: 45}
