# A scenario's terrain as planner map nodes (felis_world_map), and the node file of it for
# felis_planner's map_source height_field_file (felis_planner_map).
felis_library(felis_world_map SOURCES src/world_map.cpp PUBLIC_LINK felis_sim_world Eigen3::Eigen)
felis_executable(felis_planner_map SOURCES src/main.cpp LINK felis_world_map felis_sim_scenario felis_sim_world)
