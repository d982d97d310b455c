# Tests of the meso-scope cores and services.
add_subdirectory(behavior)
felis_test(topology_matcher_test SOURCES topology_matcher_test.cpp LINK felis_localization)
felis_test(map_alignment_test SOURCES map_alignment_test.cpp LINK felis_localization)
felis_test(leg_odometry_test SOURCES leg_odometry_test.cpp LINK felis_localization)
felis_test(leg_odometry_plant_test SOURCES leg_odometry_plant_test.cpp
  LINK felis_localization felis_navigation_episode felis_sim_runner felis_sim_scripted_motion TIMEOUT 300)

# The localization service as a real process (private network namespace): IMU, joint states, feet
# and a synthetic topology in; odometry, the corrected pose and the map out; kill -9 and restart.
felis_test(localization_service_test SOURCES localization_service_test.cpp
  LINK felis_ipc felis_msgs felis_robot felis_process Eigen3::Eigen NETNS TIMEOUT 120)
target_compile_definitions(localization_service_test PRIVATE
  FELIS_LOCALIZATION="$<TARGET_FILE:felis_localization_service>"
  FELIS_SIM_CONFIG="${PROJECT_SOURCE_DIR}/orchestration/stacks/sim/localization.yaml")
add_dependencies(localization_service_test felis_localization_service)
