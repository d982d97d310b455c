# Localization and mapping from the topology (Th. 5.1) with a leg-inertial odometry prior: pure
# cores, no IPC.
felis_library(felis_localization
  SOURCES src/topology_matcher.cpp src/leg_odometry.cpp src/map_alignment.cpp
  PUBLIC_LINK felis_robot Eigen3::Eigen)

# The localization service (node shell over the cores); the binary is felis_localization.
felis_executable(felis_localization_service SOURCES src/localization_service.cpp
  LINK felis_localization felis_robot felis_node felis_ipc felis_msgs)
set_target_properties(felis_localization_service PROPERTIES OUTPUT_NAME felis_localization)
