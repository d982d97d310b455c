# The `felis` command line: one binary, subcommands.
felis_executable(felis
  SOURCES src/main.cpp src/topic_commands.cpp src/node_commands.cpp
  LINK felis_ipc felis_registry felis_bench_ipc CLI11::CLI11)
target_include_directories(felis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
