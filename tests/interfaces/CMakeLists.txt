add_subdirectory(registry)
add_subdirectory(ipc)
add_subdirectory(node)
add_subdirectory(robot)
