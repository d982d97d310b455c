add_subdirectory(registry)
add_subdirectory(ipc)
add_subdirectory(node)
