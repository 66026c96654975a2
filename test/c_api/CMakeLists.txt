# The C API from a test written in C (compiled as C99, linked by the C++ toolchain for the library).
enable_language(C)
add_executable(vio_c_api_test ${CMAKE_CURRENT_SOURCE_DIR}/vio_c_api_test.c)
set_target_properties(vio_c_api_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                                LINKER_LANGUAGE CXX)
target_compile_options(vio_c_api_test PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(vio_c_api_test PRIVATE vio_c)
add_test(NAME vio_c_api COMMAND vio_c_api_test ${PROJECT_SOURCE_DIR}/configs/euroc_mono.yaml ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(vio_c_api PROPERTIES LABELS threaded TIMEOUT 120)
add_dependencies(threaded_subset vio_c_api_test)
