felis_executable(ipc_test_peer SOURCES ipc_test_peer.cpp LINK felis_ipc)

felis_test(ipc_integration_test SOURCES ipc_integration_test.cpp LINK felis_ipc NETNS TIMEOUT 300)
target_link_libraries(ipc_integration_test PRIVATE felis_process)
target_compile_definitions(ipc_integration_test PRIVATE FELIS_IPC_TEST_PEER="$<TARGET_FILE:ipc_test_peer>")
add_dependencies(ipc_integration_test ipc_test_peer)

felis_test(ipc_unit_test SOURCES ipc_unit_test.cpp LINK felis_ipc)

add_test(NAME ipc_multi_host_test
  COMMAND ${FELIS_NETNS_RUN} ${CMAKE_CURRENT_SOURCE_DIR}/multi_host_test.sh
          $<TARGET_FILE:felis_example_talker> $<TARGET_FILE:felis>)
set_tests_properties(ipc_multi_host_test PROPERTIES TIMEOUT 120 ENVIRONMENT FELIS_REQUIRE_NETNS=1)
