# Child processes with a stdout pipe, for tools, benchmarks and tests (header-only).
add_library(felis_process INTERFACE)
target_include_directories(felis_process INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
