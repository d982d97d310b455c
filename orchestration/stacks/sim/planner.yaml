# felis_planner in the simulation stack. No meso localization publishes /meso/localization/map
# yet, so the map is the default scenario's terrain sampled on a 0.25 m grid (ground and the
# barriers present at t = 0; the sudden obstacle is left for the robot to report), written by
#   felis_planner_map simulation/scenarios/default.yaml -o orchestration/stacks/sim/default_map.txt
# (tools/planner_map). Regenerate it when the scenario's world changes.
planner: neural
map_source: height_field_file
map_file: default_map.txt
embodiment:
  max_slope: 25.0   # deg
# A track attention stops reporting (a track while its graph grows, false bumps of the rough
# ground) leaves the map after 3 s, also under the head (obstacle_memory_distance 0, the default):
# with 0.6 m seed 334 of the main job no longer walked into the cuboid it had forgotten while
# standing next to it, but stack_short (CI) kept attention's reports of its wall's end while
# passing it and detoured past its 90 s.
obstacle_forget_time: 3.0
# The assembled LRF sweeps are not used: walking, they put false steps of 6-18 cm into the cells
# straight ahead at 1.5-5 m (the base's motion over a 2 s sweep is not compensated) and the legs
# into the cells under the body, so that the path was blocked after every sweep (main job, seed 42:
# 66 of 82 replans, 43 of them without a path).
lrf_sweeps: false
