# Planners over the cognitive map (Th. 4.2): the planning graph (Alg. 9), the neural planner
# (FT + SP-BT) and the Dijkstra/A* reference behind one Planner interface. No IPC.
felis_library(felis_planner
  SOURCES src/planning_graph.cpp src/graph_search.cpp src/neural_planner.cpp
  PUBLIC_LINK felis_cognitive_map Eigen3::Eigen)
