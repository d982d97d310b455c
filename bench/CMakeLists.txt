add_subdirectory(ipc)
add_subdirectory(sim_sensors)
add_subdirectory(sim)
felis_add_parts(dynamixel tof attention locomotion planner localization behaviour)
