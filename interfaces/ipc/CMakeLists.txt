# The IPC library: Fast DDS is included by src/participant.cpp only.
felis_library(felis_ipc
  SOURCES src/participant.cpp src/transport.cpp src/shm_janitor.cpp src/validation.cpp src/frames.cpp
  PUBLIC_LINK felis_registry felis_msgs spdlog::spdlog Threads::Threads
  PRIVATE_LINK fastrtps fastcdr yaml-cpp)
