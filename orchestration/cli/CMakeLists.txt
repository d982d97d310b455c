# The `felis` command line: one binary, subcommands.
felis_executable(felis
  SOURCES src/main.cpp src/topic_commands.cpp src/node_commands.cpp src/record_command.cpp src/launch_command.cpp src/deploy_command.cpp
  LINK felis_ipc felis_registry felis_recorder felis_launch felis_deploy felis_bench_ipc felis_bench_sim_core CLI11::CLI11)
target_include_directories(felis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
