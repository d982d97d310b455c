add_subdirectory(cli)
add_subdirectory(record)
add_subdirectory(launch)
add_subdirectory(deploy)
