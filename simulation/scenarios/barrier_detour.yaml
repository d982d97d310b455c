# The planning and path-following loop on its own (no sudden obstacle, flat ground): the goal lies
# behind a wall that the planned route must go round, with turns of about 30-40 deg on the way.
# What `felis sim run --motion navigate` is tested on in CI (tests/orchestration/cli).
name: barrier_detour
description: Flat ground, a 2 m wall across the direct line, goal 4.5 m ahead behind it.
seed: 5
duration: 150
world:
  kind: flat
  boxes:
    - {box: {name: wall, size: [0.25, 2.0, 0.6]}, pose: {x: 2.25, y: 0.5}}
start: {x: 0, y: 0, yaw_deg: 0}
goal: {x: 4.5, y: 0.0, tolerance: 0.35}
success:
  reach_goal: true
  max_time_to_goal: 150
  no_fall: {min_base_height: 0.12, max_tilt_deg: 45}
