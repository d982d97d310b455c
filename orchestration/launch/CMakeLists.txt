# Stack files and the supervisor behind `felis launch`.
felis_library(felis_launch SOURCES src/stack.cpp src/supervisor.cpp
  PUBLIC_LINK felis_ipc felis_registry PRIVATE_LINK yaml-cpp)
