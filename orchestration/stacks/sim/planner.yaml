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
# Attention reports the rough ground itself as obstacles now and then (3-9 cm tracks for a few
# frames on the 3 cm field); a track it stops reporting leaves the map after 3 s.
obstacle_forget_time: 3.0
