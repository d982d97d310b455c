# Sensor models of the simulation: ray-cast depth sensors (quad ToF head, dual LRF) over an Embree
# scene of the world, and IMU / foot-sensor noise. Embree is included by src/ray_scene.cpp only.
felis_library(felis_sim_sensors
  SOURCES src/ray_scene.cpp src/tof.cpp src/lrf.cpp src/imu_noise.cpp src/foot_sensor.cpp
  PUBLIC_LINK felis_sim_world Eigen3::Eigen Threads::Threads
  PRIVATE_LINK embree)
# tof_frame.h uses the layout of felis::ipc::PointCloudFrame (header only; no Fast DDS).
target_include_directories(felis_sim_sensors PUBLIC ${PROJECT_SOURCE_DIR}/interfaces/ipc/include)
set_target_properties(felis_sim_sensors PROPERTIES POSITION_INDEPENDENT_CODE ON)
