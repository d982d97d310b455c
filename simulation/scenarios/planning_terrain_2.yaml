# Th. 4.2.4.1, second experiment: start {0.2, 7} -> target {6.5, 11.5}.
name: planning_terrain_2
description: Planned route across the Fig. 4.11-style terrain from unit (0.2, 7) to (6.5, 11.5).
seed: 12
duration: 300
world: {kind: planning}
start: {x: 0.1, y: 3.5, yaw_deg: 30}
goal: {x: 3.25, y: 5.75, tolerance: 0.3}
success:
  reach_goal: true
  no_fall: {min_base_height: 0.10, max_tilt_deg: 45}
