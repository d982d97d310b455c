felis_test(sim_scenario_test SOURCES scenario_test.cpp LINK felis_sim_scenario)
target_compile_definitions(sim_scenario_test PRIVATE FELIS_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/simulation/scenarios")

# The simulation headers compile as C++17 (the Simbody plant's standard).
felis_test(sim_headers_cxx17_test SOURCES headers_cxx17_test.cpp LINK felis_sim_scenario felis_sim_sensors)
set_target_properties(sim_headers_cxx17_test PROPERTIES CXX_STANDARD 17)
