# The attention benchmark: DD-GNG (attention loop closed), plain GNG-U and the PCL peer (normal
# estimation + region growing, labelled with felis' rules) on the same synthetic quad ToF frames
# (floor + box + wall); per-stage times, label accuracy, density ratio, speed-up (JSON lines).
# PCL (libpcl-dev) is used here only, and its headers only in src/pcl_pipeline.cpp.
find_package(PCL 1.13 REQUIRED COMPONENTS common features search segmentation kdtree)
# PCL's component targets carry all of VTK (an optional dependency of pcl_2d, whose VTK::mpi needs
# MPI targets) although these libraries do not load it: link the libraries themselves.
add_library(felis_bench_pcl INTERFACE)
target_include_directories(felis_bench_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(felis_bench_pcl INTERFACE ${PCL_COMMON_LIBRARY} ${PCL_FEATURES_LIBRARY} ${PCL_SEARCH_LIBRARY}
  ${PCL_SEGMENTATION_LIBRARY} ${PCL_KDTREE_LIBRARY} ${PCL_OCTREE_LIBRARY} FLANN::FLANN)
felis_library(felis_bench_attention_core
  SOURCES src/attention_bench.cpp src/pcl_pipeline.cpp
          ${PROJECT_SOURCE_DIR}/tests/services/micro/attention/support/synthetic_scene.cpp
  PUBLIC_LINK felis_attention_core
  PRIVATE_LINK felis_bench_pcl)
target_include_directories(felis_bench_attention_core PRIVATE ${PROJECT_SOURCE_DIR}/tests/services/micro/attention/support)
target_compile_definitions(felis_bench_attention_core PRIVATE FELIS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

felis_executable(felis_bench_attention SOURCES src/main.cpp LINK felis_bench_attention_core CLI11::CLI11)
