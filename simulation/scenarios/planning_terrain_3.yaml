# Th. 4.2.4.1, third experiment: start {11.2, 9} -> target {7.0, 1.0}, with a sudden obstacle on
# the way (Th. 4.2.4: the planner re-plans when the sensors find an unpredicted obstacle).
name: planning_terrain_3
description: Planned route from unit (11.2, 9) to (7, 1); a cuboid appears on the route at 40 s.
seed: 13
duration: 300
world: {kind: planning}
start: {x: 5.6, y: 4.5, yaw_deg: -120}
goal: {x: 3.5, y: 0.5, tolerance: 0.3}
events:
  - {at: 40.0, kind: obstacle_appears, box: cuboid_600x200x45, pose: {x: 4.9, y: 2.6, yaw_deg: 30}}
success:
  reach_goal: true
  no_fall: {min_base_height: 0.10, max_tilt_deg: 45}
