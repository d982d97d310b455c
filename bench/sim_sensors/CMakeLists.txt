# felis_bench_sensors: fused ToF frame and LRF scan render times on one core (JSON lines).
felis_executable(felis_bench_sensors SOURCES src/sensors_bench.cpp LINK felis_sim_sensors)
target_compile_definitions(felis_bench_sensors PRIVATE FELIS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
