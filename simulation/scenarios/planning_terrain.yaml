# Th. 4.2.4.1, Fig. 4.11, first experiment: start {0.5, 11} -> target {11.0, 1.0} (grid units of
# 0.5 m) across the 12 x 12 unit uneven terrain; the ridge along v = 6 forces the route east.
name: planning_terrain
description: Planned route across the Fig. 4.11-style terrain from unit (0.5, 11) to (11, 1).
seed: 11
duration: 300
world: {kind: planning, unit: 0.5}
start: {x: 0.25, y: 5.5, yaw_deg: -45}
goal: {x: 5.5, y: 0.5, tolerance: 0.3}
success:
  reach_goal: true
  no_fall: {min_base_height: 0.10, max_tilt_deg: 45}
