# Tests of the locomotion cores (services/micro/locomotion) and the gait analysis library.
foreach(t rhythm_generator pattern_formation muscle reflex controller)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}_test.cpp)
    felis_test(locomotion_${t}_test SOURCES ${t}_test.cpp LINK felis_locomotion)
    target_compile_definitions(locomotion_${t}_test PRIVATE
      FELIS_LOCOMOTION_CONFIG="${CMAKE_SOURCE_DIR}/services/micro/locomotion/config/locomotion.yaml")
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gait_analysis_test.cpp)
  felis_test(gait_analysis_test SOURCES gait_analysis_test.cpp LINK felis_gait_analysis)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/walk_scenario_test.cpp)
  felis_test(locomotion_walk_scenario_test SOURCES walk_scenario_test.cpp
    LINK felis_locomotion_episode felis_gait_analysis felis_optimize TIMEOUT 240)
  target_compile_definitions(locomotion_walk_scenario_test PRIVATE
    FELIS_GAIT_SWEEP_SCENARIO="${CMAKE_SOURCE_DIR}/simulation/scenarios/gait_sweep.yaml")
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/locomotion_service_test.cpp)
  felis_test(locomotion_service_test SOURCES locomotion_service_test.cpp
    LINK felis_ipc felis_registry felis_msgs felis_process felis_robot NETNS TIMEOUT 240)
  target_compile_definitions(locomotion_service_test PRIVATE
    FELIS_LOCOMOTION="$<TARGET_FILE:felis_locomotion_service>")
  add_dependencies(locomotion_service_test felis_locomotion_service)
endif()
