add_subdirectory(record)
add_subdirectory(launch)
add_subdirectory(cli)
