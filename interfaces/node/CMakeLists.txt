# Node framework.
#   felis_node_core  the IPC-free parts: parameters, lifecycle, clocks, executor and loop
#                    statistics, logging. Usable by pure cores, tests and offline tools.
#   felis_node       the DDS-backed Node on top of felis_node_core and felis_ipc (below).
felis_library(felis_node_core
  SOURCES
    src/params.cpp
    src/lifecycle.cpp
    src/clock.cpp
    src/loop_stats.cpp
    src/executor.cpp
    src/logging.cpp
  PUBLIC_LINK yaml-cpp spdlog::spdlog fmt::fmt Threads::Threads)
# Linkable into shared libraries as well as executables.
set_target_properties(felis_node_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The DDS-backed Node: participant, executor, lifecycle over topics, heartbeats, run_node().
felis_library(felis_node
  SOURCES src/node.cpp
  PUBLIC_LINK felis_node_core felis_ipc felis_registry
  PRIVATE_LINK CLI11::CLI11)
