felis_test(navigation_episode_test SOURCES navigation_episode_test.cpp LINK felis_navigation_episode felis_sim_scripted_motion
  TIMEOUT 120)
target_compile_definitions(navigation_episode_test PRIVATE FELIS_SCENARIOS="${CMAKE_SOURCE_DIR}/simulation/scenarios"
  FELIS_STEERING="${CMAKE_SOURCE_DIR}/services/micro/locomotion/config/steering.yaml")
