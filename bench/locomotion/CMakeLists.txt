# Locomotion benchmarks and the closed-loop episode tool (controller core + Simbody plant,
# in-process; SPEC §1 allows bench/ to join them).
felis_library(felis_bench_locomotion_core
  SOURCES src/locomotion_bench.cpp
  PUBLIC_LINK felis_optimize felis_locomotion_episode)
target_compile_definitions(felis_bench_locomotion_core PRIVATE FELIS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
felis_executable(felis_bench_locomotion
  SOURCES src/step_bench.cpp
  LINK felis_bench_locomotion_core CLI11::CLI11)
# (target name differs from the binary's: felis_locomotion_episode is the tools/ library)
felis_executable(felis_locomotion_episode_cli
  SOURCES src/episode.cpp
  LINK felis_locomotion_episode CLI11::CLI11)
set_target_properties(felis_locomotion_episode_cli PROPERTIES OUTPUT_NAME felis_locomotion_episode)
