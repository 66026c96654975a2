# Everything that touches files, flags and plots lives under tools/.
add_subdirectory(io)
add_subdirectory(eval)
add_subdirectory(sim)
add_subdirectory(track)
add_subdirectory(timeshift)
add_subdirectory(init_bench)
add_subdirectory(estimator_bench)
add_subdirectory(run)
