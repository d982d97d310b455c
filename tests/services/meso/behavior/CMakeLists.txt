# Behaviour coordination and path following cores.
felis_test(path_follower_test SOURCES path_follower_test.cpp LINK felis_behavior)

# The behaviour service as a real process (private network namespace).
felis_test(behavior_service_test SOURCES behavior_service_test.cpp
  LINK felis_ipc felis_msgs felis_process NETNS TIMEOUT 120)
target_compile_definitions(behavior_service_test PRIVATE FELIS_BEHAVIOR="$<TARGET_FILE:felis_behavior_service>")
add_dependencies(behavior_service_test felis_behavior_service)
