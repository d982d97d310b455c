# Unit tests of felis_node_core: one binary per unit, no DDS, no wall-clock timing assertions.
felis_test(node_params_test SOURCES params_test.cpp LINK felis_node_core)
felis_test(node_lifecycle_test SOURCES lifecycle_test.cpp LINK felis_node_core)
felis_test(node_clock_test SOURCES clock_test.cpp LINK felis_node_core)
felis_test(node_loop_stats_test SOURCES loop_stats_test.cpp LINK felis_node_core)
felis_test(node_executor_test SOURCES executor_test.cpp LINK felis_node_core)
felis_test(node_stamped_stream_test SOURCES stamped_stream_test.cpp LINK felis_node_core)
felis_test(node_logging_test SOURCES logging_test.cpp LINK felis_node_core)

# The DDS-backed Node as a real process (the example nodes), driven over real topics.
felis_test(node_integration_test SOURCES node_integration_test.cpp LINK felis_node felis_process NETNS TIMEOUT 300)
target_compile_definitions(node_integration_test PRIVATE
  FELIS_TALKER="$<TARGET_FILE:felis_example_talker>" FELIS_LISTENER="$<TARGET_FILE:felis_example_listener>")
add_dependencies(node_integration_test felis_example_talker felis_example_listener)
