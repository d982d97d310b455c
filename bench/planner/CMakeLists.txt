# The macro-scope planner benchmark: the neural planner, Dijkstra, A* and the OMPL peers (RRT*,
# PRM*, BIT*) on the same cognitive maps (JSON lines). OMPL is used here only, and its headers
# only in src/ompl_planners.cpp.
find_package(ompl REQUIRED)
felis_library(felis_bench_planner_core
  SOURCES src/planner_bench.cpp src/ompl_planners.cpp
  PUBLIC_LINK felis_planner felis_cognitive_map
  PRIVATE_LINK felis_sim_world felis_attention_core ${OMPL_LIBRARIES})
target_include_directories(felis_bench_planner_core SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_compile_definitions(felis_bench_planner_core PRIVATE FELIS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

felis_executable(felis_bench_planner SOURCES src/main.cpp LINK felis_bench_planner_core CLI11::CLI11)
