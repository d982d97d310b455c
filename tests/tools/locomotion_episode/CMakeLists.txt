felis_test(locomotion_episode_test SOURCES locomotion_episode_test.cpp LINK felis_locomotion_episode TIMEOUT 120)
felis_test(scenario_walk_test SOURCES scenario_walk_test.cpp LINK felis_locomotion_episode TIMEOUT 120)
target_compile_definitions(scenario_walk_test PRIVATE FELIS_SCENARIOS="${CMAKE_SOURCE_DIR}/simulation/scenarios"
  FELIS_STEERING="${CMAKE_SOURCE_DIR}/services/micro/locomotion/config/steering.yaml")
