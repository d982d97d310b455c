felis_test(cli_optimize_test SOURCES cli_optimize_test.cpp LINK felis_locomotion felis_process TIMEOUT 180)
target_compile_definitions(cli_optimize_test PRIVATE FELIS_CLI="$<TARGET_FILE:felis>")
add_dependencies(cli_optimize_test felis)
