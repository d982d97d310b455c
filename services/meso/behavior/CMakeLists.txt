# Behaviour coordination (Th. 5.2) and path following (Th. 4.2.5): pure cores, no IPC; their
# parameters through node::ParamSchema (felis_node_core, no DDS).
felis_library(felis_behavior
  SOURCES src/walking_reference.cpp src/path_follower.cpp src/config.cpp
  PUBLIC_LINK felis_node_core Eigen3::Eigen)

# The behaviour service (node shell over the path follower); the binary is felis_behavior.
felis_executable(felis_behavior_service SOURCES src/behavior_service.cpp
  LINK felis_behavior felis_node felis_msgs fmt::fmt)
set_target_properties(felis_behavior_service PROPERTIES OUTPUT_NAME felis_behavior)
