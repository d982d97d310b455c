felis_test(mcap_test SOURCES mcap_test.cpp LINK felis_mcap felis_msgs felis_registry)

# Our files read by an independent implementation: @mcap/core (npm, web_dashboard/node_modules).
find_program(FELIS_NODE node REQUIRED)
felis_test(mcap_independent_reader_test SOURCES mcap_independent_reader_test.cpp LINK felis_mcap felis_msgs felis_process)
target_compile_definitions(mcap_independent_reader_test PRIVATE FELIS_NODE="${FELIS_NODE}"
  FELIS_MCAP_SUMMARY="${CMAKE_SOURCE_DIR}/web_dashboard/tools/mcap_summary.mjs")
