# Tests of the benchmarks under bench/ (mirrors bench/CMakeLists.txt).
felis_add_parts(dynamixel tof attention locomotion planner localization)
