find_program(FELIS_SYSTEMD_ANALYZE systemd-analyze REQUIRED)
felis_test(deploy_test SOURCES deploy_test.cpp LINK felis_process)
target_compile_definitions(deploy_test PRIVATE FELIS_CLI="$<TARGET_FILE:felis>"
  FELIS_SYSTEMD_ANALYZE="${FELIS_SYSTEMD_ANALYZE}" FELIS_MINIMAL_STACK="${CMAKE_SOURCE_DIR}/orchestration/stacks/minimal.yaml")
add_dependencies(deploy_test felis felis_example_talker felis_example_listener)
