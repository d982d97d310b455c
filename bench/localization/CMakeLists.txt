# The localization benchmark (issue 17): the topology matcher against PCL point-to-plane ICP, GICP
# and NDT on the same simulated quad ToF frames of a closed loop (JSON lines). PCL headers only in
# src/pcl_peers.cpp.
find_package(PCL 1.13 REQUIRED COMPONENTS common features search kdtree filters registration)
# As bench/attention: link PCL's libraries themselves, not the component targets (they drag VTK).
add_library(felis_bench_pcl_registration INTERFACE)
target_include_directories(felis_bench_pcl_registration SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(felis_bench_pcl_registration INTERFACE ${PCL_COMMON_LIBRARY} ${PCL_FEATURES_LIBRARY}
  ${PCL_SEARCH_LIBRARY} ${PCL_KDTREE_LIBRARY} ${PCL_FILTERS_LIBRARY} ${PCL_REGISTRATION_LIBRARY} ${PCL_OCTREE_LIBRARY}
  FLANN::FLANN)
felis_library(felis_bench_localization_core
  SOURCES src/localization_bench.cpp src/pcl_peers.cpp
  PUBLIC_LINK Eigen3::Eigen
  PRIVATE_LINK felis_localization felis_attention_core felis_sim_sensors felis_sim_world felis_bench_pcl_registration)
target_compile_definitions(felis_bench_localization_core PRIVATE FELIS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

felis_executable(felis_bench_localization SOURCES src/main.cpp LINK felis_bench_localization_core CLI11::CLI11)
# GCC 12 reports maybe-uninitialized / array-bounds inside Eigen's JacobiSVD and SSE loads as
# instantiated by PCL's registration templates (false positives in system headers' inlined code).
set_source_files_properties(src/pcl_peers.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-Wno-array-bounds")

# The localization core replayed on recorded runs of the whole stack (MCAP), against ground truth.
felis_executable(felis_bench_localization_replay SOURCES src/replay_main.cpp
  LINK felis_localization felis_mcap felis_msgs yaml-cpp fmt::fmt CLI11::CLI11)
