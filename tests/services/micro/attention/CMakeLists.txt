# Synthetic clouds with known geometry, shared by the tests and bench/attention.
add_library(felis_attention_synthetic STATIC support/synthetic_scene.cpp)
target_include_directories(felis_attention_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(felis_attention_synthetic PUBLIC felis_attention_core)
felis_target_defaults(felis_attention_synthetic)

felis_test(attention_dd_gng_test SOURCES dd_gng_test.cpp LINK felis_attention_synthetic)
felis_test(attention_surfaces_test SOURCES surfaces_test.cpp LINK felis_attention_synthetic)
felis_test(attention_affordance_test SOURCES affordance_test.cpp LINK felis_attention_synthetic)
felis_test(attention_rungs_test SOURCES rungs_test.cpp LINK felis_attention_synthetic)

# The service as a real process (private network namespace), fed a synthetic ToF stream.
felis_test(attention_service_test SOURCES attention_service_test.cpp
  LINK felis_attention_synthetic felis_ipc felis_msgs felis_process NETNS TIMEOUT 120)
target_compile_definitions(attention_service_test PRIVATE FELIS_ATTENTION="$<TARGET_FILE:felis_attention>")
add_dependencies(attention_service_test felis_attention)

# The cores on the simulated ToF head in the scenes of Th. 3.3.6 and 5.4.5 (tests may join them).
felis_test(attention_sim_scene_test SOURCES sim_scene_test.cpp
  LINK felis_attention_core felis_sim_runner felis_sim_scripted_motion felis_locomotion_episode TIMEOUT 300)
target_link_libraries(attention_sim_scene_test PRIVATE yaml-cpp)
target_compile_definitions(attention_sim_scene_test PRIVATE
  FELIS_ATTENTION_CONFIG="${PROJECT_SOURCE_DIR}/orchestration/stacks/sim/attention.yaml")
