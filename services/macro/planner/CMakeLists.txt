# Planners over the cognitive map (Th. 4.2): the planning graph (Alg. 9), the neural planner
# (FT + SP-BT) and the Dijkstra/A* reference behind one Planner interface. No IPC.
felis_library(felis_planner
  SOURCES src/planning_graph.cpp src/graph_search.cpp src/neural_planner.cpp src/progress_monitor.cpp
  PUBLIC_LINK felis_cognitive_map Eigen3::Eigen)

# The planner service (node shell over the cores); the binary is felis_planner.
felis_executable(felis_planner_service SOURCES src/planner_service.cpp
  LINK felis_planner felis_cognitive_map felis_node felis_ipc felis_msgs)
set_target_properties(felis_planner_service PROPERTIES OUTPUT_NAME felis_planner)
