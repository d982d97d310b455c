# The robot description (Th. App. A): felis_cat.yaml and its loader. Part of the contract
# between layers (SPEC §1), so it lives with interfaces/. No IPC, no Simbody; the headers are
# C++17 so that the Simbody plant can include them.
felis_library(felis_robot
  SOURCES src/robot_description.cpp src/kinematics.cpp
  PUBLIC_LINK Eigen3::Eigen
  PRIVATE_LINK yaml-cpp fmt::fmt)
target_compile_definitions(felis_robot PRIVATE
  FELIS_ROBOT_DESCRIPTION_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
set_target_properties(felis_robot PROPERTIES POSITION_INDEPENDENT_CODE ON)
