# The whole stack's short test (tests/orchestration/launch): the main job's situations in 90 s:
# rough ground, a wall across the direct line to the goal, and a sudden cuboid on the way round.
# 90 s since the robot stands 2 s at the start (the gyro's calibration): with it, seed 7 walked a
# long way round rough-ground bumps attention reported south of the wall and arrived at ~75 s.
name: stack_short
description: >-
  Rough ground (3 cm, seeded), a 2.4 m wall across the direct line (closed to the north), a 300x200x40 mm cuboid
  appearing on the way round it at 3 s, goal 4.5 m ahead.
seed: 7
duration: 90
control_period: 0.005
world:
  kind: rough
  amplitude: 0.03
  size: 10
  center_x: 2.5
  wavelength: 1.2
  flat_radius: 0.6
  boxes:
    # As in the main job: the way round is south of the wall (y < -0.7), the north one closed.
    - {box: {name: wall, size: [0.25, 2.4, 0.6]}, pose: {x: 2.5, y: 0.5}}
    - {box: {name: wall_north, size: [1.5, 0.25, 0.6]}, pose: {x: 1.75, y: 1.7}}
start: {x: 0, y: 0, yaw_deg: 0}
goal: {x: 4.5, y: 0.0, tolerance: 0.35}
events:
  - {at: 3.0, kind: obstacle_appears, box: cuboid_300x200x40, pose: {x: 1.2, y: -0.45, yaw_deg: 65}}
success:
  reach_goal: true
  max_time_to_goal: 90
  no_fall: {min_base_height: 0.12, max_tilt_deg: 45}
