# felis_bench_planner on the thesis grid (short OMPL budget), and `felis bench planner` dispatching
# to it. No DDS participant: no network namespace needed.
felis_test(bench_planner_cli_test SOURCES bench_planner_cli_test.cpp LINK protobuf::libprotobuf TIMEOUT 180)
target_include_directories(bench_planner_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/attention)
target_compile_definitions(bench_planner_cli_test PRIVATE FELIS_BENCH_PLANNER="$<TARGET_FILE:felis_bench_planner>"
  FELIS_CLI="$<TARGET_FILE:felis>")
add_dependencies(bench_planner_cli_test felis_bench_planner felis)
