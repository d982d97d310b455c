# Offline tools that join a controller core with the plant in-process (SPEC §1, §6.5).
add_subdirectory(locomotion_episode)
add_subdirectory(navigation_episode)
add_subdirectory(planner_map)
add_subdirectory(optimize)
