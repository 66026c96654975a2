# A downstream project that finds the installed package: proves `cmake --install` + find_package work.
cmake_minimum_required(VERSION 3.16)
project(vio_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(vio REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE vio::vio_core vio::vio_io vio::vio_options vio::backend_pipeline)
