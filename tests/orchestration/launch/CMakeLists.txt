felis_test(launch_stack_test SOURCES stack_test.cpp LINK felis_launch)
target_compile_definitions(launch_stack_test PRIVATE FELIS_STACK_DIR="${PROJECT_SOURCE_DIR}/orchestration/stacks"
  FELIS_BUILD_DIR="${PROJECT_BINARY_DIR}")

felis_test(launch_supervisor_test SOURCES supervisor_test.cpp LINK felis_launch felis_mcap felis_process NETNS TIMEOUT 300)
target_compile_definitions(launch_supervisor_test PRIVATE FELIS_CLI="$<TARGET_FILE:felis>"
  FELIS_EXAMPLES_DIR="$<TARGET_FILE_DIR:felis_example_talker>")
add_dependencies(launch_supervisor_test felis felis_example_talker felis_example_listener)

felis_test(launch_sim_full_test SOURCES sim_full_test.cpp LINK felis_mcap felis_process felis_msgs NETNS TIMEOUT 900)
target_compile_definitions(launch_sim_full_test PRIVATE FELIS_CLI="$<TARGET_FILE:felis>"
  FELIS_PLANNER_MAP="$<TARGET_FILE:felis_planner_map>" FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(launch_sim_full_test felis felis_planner_map felis_sim felis_hal_dynamixel felis_hal_imu felis_hal_foot
  felis_hal_lrf felis_hal_tof felis_locomotion_service felis_attention felis_localization_service felis_planner_service
  felis_behavior_service)
