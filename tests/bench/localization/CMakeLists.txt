# felis_bench_localization on a short stretch of both worlds: valid JSON lines for every method;
# `felis bench localization` dispatching to it.
# No DDS participant: no network namespace needed.
felis_test(bench_localization_cli_test SOURCES bench_localization_cli_test.cpp LINK protobuf::libprotobuf TIMEOUT 300)
target_include_directories(bench_localization_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/attention)
target_compile_definitions(bench_localization_cli_test PRIVATE
  FELIS_BENCH_LOCALIZATION="$<TARGET_FILE:felis_bench_localization>" FELIS_CLI="$<TARGET_FILE:felis>")
add_dependencies(bench_localization_cli_test felis_bench_localization felis)

# felis_bench_localization_replay on a synthetic recorded run written by the test.
felis_test(bench_localization_replay_test SOURCES replay_test.cpp LINK felis_mcap felis_msgs protobuf::libprotobuf)
target_include_directories(bench_localization_replay_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/attention)
target_compile_definitions(bench_localization_replay_test PRIVATE
  FELIS_BENCH_LOCALIZATION_REPLAY="$<TARGET_FILE:felis_bench_localization_replay>")
add_dependencies(bench_localization_replay_test felis_bench_localization_replay)
