# Unit tests of felis_node_core: one binary per unit, no DDS, no wall-clock timing assertions.
felis_test(node_params_test SOURCES params_test.cpp LINK felis_node_core)
felis_test(node_lifecycle_test SOURCES lifecycle_test.cpp LINK felis_node_core)
felis_test(node_clock_test SOURCES clock_test.cpp LINK felis_node_core)
felis_test(node_loop_stats_test SOURCES loop_stats_test.cpp LINK felis_node_core)
felis_test(node_executor_test SOURCES executor_test.cpp LINK felis_node_core)
felis_test(node_logging_test SOURCES logging_test.cpp LINK felis_node_core)
