add_subdirectory(cli)
add_subdirectory(record)
add_subdirectory(launch)
