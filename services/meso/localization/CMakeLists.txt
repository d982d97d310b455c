# Localization and mapping from the topology (Th. 5.1) with a leg-inertial odometry prior: pure
# cores, no IPC.
felis_library(felis_localization
  SOURCES src/topology_matcher.cpp src/leg_odometry.cpp
  PUBLIC_LINK felis_robot Eigen3::Eigen)
