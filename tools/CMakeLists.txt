# Everything that touches files, flags and plots lives under tools/.
add_subdirectory(io)
