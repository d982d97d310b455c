# The `felis` command line: one binary, subcommands.
felis_executable(felis
  SOURCES src/main.cpp src/topic_commands.cpp src/node_commands.cpp src/record_command.cpp src/launch_command.cpp src/deploy_command.cpp src/dashboard_command.cpp src/log_command.cpp src/sim_command.cpp
  LINK felis_ipc felis_registry felis_recorder felis_launch felis_deploy felis_bench_ipc felis_bench_sim_core felis_sim_messages felis_sim_scripted_motion felis_locomotion felis_gait_analysis CLI11::CLI11)
target_include_directories(felis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# felis optimize, felis bench locomotion (tools/optimize, bench/locomotion).
target_sources(felis PRIVATE src/optimize_command.cpp)
target_link_libraries(felis PRIVATE felis_optimize felis_bench_locomotion_core felis_navigation_episode)
# felis bench attention (bench/attention).
target_sources(felis PRIVATE src/bench_attention_command.cpp)
target_link_libraries(felis PRIVATE felis_bench_attention_core)
# felis bench planner, localization, behaviour (bench/planner, bench/localization, bench/behaviour): exec their
# binaries, found next to felis or in this build tree.
target_sources(felis PRIVATE src/bench_exec_commands.cpp)
if(TARGET felis_bench_planner)
  target_compile_definitions(felis PRIVATE FELIS_BENCH_PLANNER_EXE="$<TARGET_FILE:felis_bench_planner>")
endif()
if(TARGET felis_bench_localization)
  target_compile_definitions(felis PRIVATE FELIS_BENCH_LOCALIZATION_EXE="$<TARGET_FILE:felis_bench_localization>")
endif()
if(TARGET felis_bench_behaviour)
  target_compile_definitions(felis PRIVATE FELIS_BENCH_BEHAVIOUR_EXE="$<TARGET_FILE:felis_bench_behaviour>")
endif()
# felis dashboard: the site built from web_dashboard (target felis_dashboard_site) and its server.
find_program(FELIS_NODE node)
target_compile_definitions(felis PRIVATE FELIS_DASHBOARD_DIR="${CMAKE_SOURCE_DIR}/web_dashboard"
  FELIS_NODE_EXECUTABLE="$<$<BOOL:${FELIS_NODE}>:${FELIS_NODE}>")
