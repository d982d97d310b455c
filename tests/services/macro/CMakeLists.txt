# Tests of the macro-scope cores (cognitive map, planners) and the planner service.
felis_test(cognitive_map_test SOURCES cognitive_map_test.cpp LINK felis_cognitive_map)
felis_test(planner_test SOURCES planner_test.cpp LINK felis_planner)
felis_test(progress_monitor_test SOURCES progress_monitor_test.cpp LINK felis_planner)

# The planner service as a real process (private network namespace): a synthetic topological map,
# pose, goals and an obstacle in, paths and the cognitive map out.
felis_test(planner_service_test SOURCES planner_service_test.cpp
  LINK felis_ipc felis_msgs felis_process felis_recorder Eigen3::Eigen NETNS TIMEOUT 180)
target_compile_definitions(planner_service_test PRIVATE FELIS_PLANNER="$<TARGET_FILE:felis_planner_service>"
  FELIS_CLI="$<TARGET_FILE:felis>")
add_dependencies(planner_service_test felis_planner_service felis)
