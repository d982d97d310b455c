add_subdirectory(record)
add_subdirectory(launch)
add_subdirectory(deploy)
add_subdirectory(cli)
