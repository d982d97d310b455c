# The dashboard's tests (web_dashboard/README.md "Tests"): a fixture log from the plant's scripted
# trot plus synthetic service topics (localized pose, walking provision, replans and a plan
# without a path among them), every message decoded with protobufjs, every registry topic through
# MCAP, `felis dashboard`, and the built site in headless Chromium (playwright-core with Debian's
# chromium). No network: npm packages come from web_dashboard/node_modules.
find_program(FELIS_NODE node REQUIRED)
set(dash ${CMAKE_SOURCE_DIR}/web_dashboard)
set(fixture ${CMAKE_CURRENT_BINARY_DIR}/fixture/trot)

felis_executable(dashboard_fixture SOURCES dashboard_fixture.cpp
  LINK felis_mcap felis_msgs felis_registry felis_robot felis_sim_plant felis_sim_scripted_motion felis_sim_world)
# The browser test needs the CLI and the built site: building the fixture builds them.
add_dependencies(dashboard_fixture felis felis_dashboard_site)

add_test(NAME dashboard_fixture_writes_a_trotting_run_with_its_expected_counts COMMAND dashboard_fixture ${fixture} 4)
set_tests_properties(dashboard_fixture_writes_a_trotting_run_with_its_expected_counts PROPERTIES FIXTURES_SETUP dashboard_log TIMEOUT 120)

add_test(NAME dashboard_reader_decodes_every_fixture_message_as_written
  COMMAND ${FELIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/decode_check.mjs ${dash} ${fixture}.mcap ${fixture}.expected.jsonl)
set_tests_properties(dashboard_reader_decodes_every_fixture_message_as_written PROPERTIES FIXTURES_REQUIRED dashboard_log TIMEOUT 120)

add_test(NAME dashboard_rules_footfalls_tilt_health_pose_error_on_hand_made_samples
  COMMAND ${FELIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/analysis_test.mjs ${dash})
set_tests_properties(dashboard_rules_footfalls_tilt_health_pose_error_on_hand_made_samples PROPERTIES TIMEOUT 60)

felis_test(mcap_schema_roundtrip_test SOURCES mcap_schema_roundtrip_test.cpp LINK felis_mcap felis_msgs felis_registry felis_process)
target_compile_definitions(mcap_schema_roundtrip_test PRIVATE FELIS_NODE="${FELIS_NODE}" FELIS_DASHBOARD_DIR="${dash}"
  FELIS_DECODE_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/decode_check.mjs")

felis_test(dashboard_command_test SOURCES dashboard_command_test.cpp LINK felis_process)
target_compile_definitions(dashboard_command_test PRIVATE FELIS_CLI="$<TARGET_FILE:felis>" FELIS_FIXTURE_LOG="${fixture}.mcap")
add_dependencies(dashboard_command_test felis felis_dashboard_site)
set_tests_properties(dashboard_command_test PROPERTIES FIXTURES_REQUIRED dashboard_log)

# Screenshots stay in <build>/tests/web_dashboard/artifacts (the test prints their paths).
add_test(NAME dashboard_in_headless_chromium_renders_every_panel_with_the_logged_counts_and_follows_the_cursor
  COMMAND ${FELIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_browser_test.mjs ${dash} $<TARGET_FILE:felis> ${fixture}
          ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
set_tests_properties(dashboard_in_headless_chromium_renders_every_panel_with_the_logged_counts_and_follows_the_cursor
  PROPERTIES FIXTURES_REQUIRED dashboard_log TIMEOUT 180)

# The same in Chromium on a log of the main job's shape (dashboard_fixture --main-job: 150 s
# simulated, its topics, rates and sizes, ~830 MB, made and deleted by the test): read by ranges
# through the MCAP index, on simulated time.
add_test(NAME dashboard_in_headless_chromium_reads_a_main_job_sized_log_on_simulated_time
  COMMAND ${FELIS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_browser_test.mjs ${dash} $<TARGET_FILE:felis> ${fixture}
          ${CMAKE_CURRENT_BINARY_DIR}/artifacts --main-job $<TARGET_FILE:dashboard_fixture>)
set_tests_properties(dashboard_in_headless_chromium_reads_a_main_job_sized_log_on_simulated_time PROPERTIES TIMEOUT 600)
