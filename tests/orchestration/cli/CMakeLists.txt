felis_test(cli_test SOURCES cli_test.cpp LINK felis_registry felis_process felis_mcap felis_msgs NETNS TIMEOUT 300)
target_compile_definitions(cli_test PRIVATE FELIS_CLI="$<TARGET_FILE:felis>"
  FELIS_TALKER="$<TARGET_FILE:felis_example_talker>" FELIS_IPC_TEST_PEER="$<TARGET_FILE:ipc_test_peer>"
  FELIS_SCENARIOS="${PROJECT_SOURCE_DIR}/simulation/scenarios")
add_dependencies(cli_test felis felis_example_talker ipc_test_peer)
