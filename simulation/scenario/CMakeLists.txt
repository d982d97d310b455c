# Scenario files: parsed and validated into plain structs, turned into worlds, scored.
felis_library(felis_sim_scenario
  SOURCES src/scenario.cpp
  PUBLIC_LINK felis_sim_world Eigen3::Eigen
  PRIVATE_LINK yaml-cpp)
set_target_properties(felis_sim_scenario PROPERTIES POSITION_INDEPENDENT_CODE ON)
