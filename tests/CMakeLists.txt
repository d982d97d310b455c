# felis_test(name SOURCES ... [LINK ...] [NETNS] [TIMEOUT s])
# One GoogleTest binary registered as one ctest test. NETNS runs it through
# tests/support/netns-run: a private network namespace (lo only, multicast on) with a private
# /dev/shm, required for every test that creates a DDS participant.
set(FELIS_NETNS_RUN ${CMAKE_CURRENT_SOURCE_DIR}/support/netns-run)
# Helpers shared by the integration tests (felis/testing/*.h), header-only.
add_library(felis_test_support INTERFACE)
target_include_directories(felis_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support/include)
target_link_libraries(felis_test_support INTERFACE felis_process)
function(felis_test name)
  cmake_parse_arguments(ARG "NETNS" "TIMEOUT" "SOURCES;LINK" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LINK} felis_test_support GTest::gtest GTest::gtest_main GTest::gmock)
  felis_target_defaults(${name})
  if(ARG_NETNS)
    add_test(NAME ${name} COMMAND ${FELIS_NETNS_RUN} $<TARGET_FILE:${name}>)
    set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT FELIS_REQUIRE_NETNS=1)
  else()
    add_test(NAME ${name} COMMAND ${name})
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()

add_subdirectory(interfaces)
add_subdirectory(simulation)
add_subdirectory(hal)
add_subdirectory(services)
add_subdirectory(orchestration)
add_subdirectory(bench)
add_subdirectory(tools)
add_subdirectory(web_dashboard)

add_test(NAME readme_node_example_is_the_compiled_example
  COMMAND ${CMAKE_COMMAND} -DREADME=${CMAKE_SOURCE_DIR}/README.md
          -DEXAMPLE=${CMAKE_SOURCE_DIR}/examples/minimal_node.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/support/readme_example.cmake)
