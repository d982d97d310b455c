felis_test(mcap_test SOURCES mcap_test.cpp LINK felis_mcap felis_msgs felis_registry)

# Our files read by an independent implementation: @mcap/core (npm, web_dashboard/node_modules).
find_program(FELIS_NODE node REQUIRED)
felis_test(mcap_independent_reader_test SOURCES mcap_independent_reader_test.cpp LINK felis_mcap felis_msgs felis_process)
target_compile_definitions(mcap_independent_reader_test PRIVATE FELIS_NODE="${FELIS_NODE}"
  FELIS_MCAP_SUMMARY="${CMAKE_SOURCE_DIR}/web_dashboard/tools/mcap_summary.mjs")

felis_test(recorder_test SOURCES recorder_test.cpp LINK felis_mcap felis_msgs felis_process NETNS TIMEOUT 300)
target_compile_definitions(recorder_test PRIVATE FELIS_CLI="$<TARGET_FILE:felis>" FELIS_TALKER="$<TARGET_FILE:felis_example_talker>"
  FELIS_IPC_TEST_PEER="$<TARGET_FILE:ipc_test_peer>" FELIS_NODE="${FELIS_NODE}"
  FELIS_MCAP_SUMMARY="${CMAKE_SOURCE_DIR}/web_dashboard/tools/mcap_summary.mjs")
add_dependencies(recorder_test felis felis_example_talker ipc_test_peer)
