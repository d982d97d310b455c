add_subdirectory(micro)
add_subdirectory(meso)
add_subdirectory(macro)
