# felis_bench_sim: real-time factor and accuracy of the Simbody plant (JSON lines).
felis_library(felis_bench_sim_core
  SOURCES src/sim_bench.cpp
  PUBLIC_LINK felis_sim_plant
  PRIVATE_LINK felis_sim_scripted_motion felis_sim_world Threads::Threads)
target_compile_definitions(felis_bench_sim_core PRIVATE FELIS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
felis_executable(felis_bench_sim SOURCES src/main.cpp LINK felis_bench_sim_core CLI11::CLI11)
