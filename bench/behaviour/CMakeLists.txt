# The behaviour benchmark (issue 19): commanded vs achieved walking of the locomotion core on the
# plant over a grid of provisions, and the reference-table interpolation peer (JSON lines).
felis_executable(felis_bench_behaviour SOURCES src/main.cpp
  LINK felis_behavior felis_locomotion_episode felis_sim_runner felis_sim_scenario CLI11::CLI11)
target_compile_definitions(felis_bench_behaviour PRIVATE
  FELIS_STEERING_PARAMS="${PROJECT_SOURCE_DIR}/services/micro/locomotion/config/steering.yaml")
