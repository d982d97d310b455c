# The node file of a scenario's terrain for felis_planner's map_source height_field_file (until
# meso localization publishes /meso/localization/map).
felis_executable(felis_planner_map SOURCES src/main.cpp LINK felis_sim_scenario felis_sim_world)
