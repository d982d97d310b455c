# One world definition (grounds, boxes, rungs), its triangle meshes and the worlds of the thesis.
felis_library(felis_sim_world
  SOURCES src/world.cpp src/worlds.cpp src/random.cpp
  PUBLIC_LINK Eigen3::Eigen)
set_target_properties(felis_sim_world PROPERTIES POSITION_INDEPENDENT_CODE ON)
