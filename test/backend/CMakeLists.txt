add_subdirectory(window)
add_subdirectory(msckf)
add_subdirectory(pipeline)
add_subdirectory(runtime)
