cmake_minimum_required(VERSION 3.16)
project(vio VERSION 0.1.0 LANGUAGES CXX)

# Self-calibrating monocular / multi-camera visual-inertial odometry.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VIO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VIO_BUILD_TOOLS "Build the command-line tools" ON)
option(VIO_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(VIO_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real EuRoC material used by some tests (see ../shared/data/README.md); tests skip what is absent")

set(VIO_SANITIZE "" CACHE STRING
    "Sanitizers for every target of this project, comma-separated: address,undefined or thread (empty: none)")
option(VIO_FUZZ "Build the libFuzzer harnesses of test/fuzz (clang only)" OFF)
include(cmake/sanitizers.cmake)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video features2d calib3d)
find_package(yaml-cpp REQUIRED)
find_package(glog REQUIRED)
find_package(gflags REQUIRED)

# Per-target warnings: only our own code, never third-party headers.
function(vio_set_warnings target)
  # -Wshadow=local is GCC's; clang (the fuzz build) has no such option.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>
                                           -Wnon-virtual-dtor)
  if(VIO_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# A library of this project: sources in <dir>/src, public headers in <dir>/include.
function(vio_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(${name} ${ARG_SOURCES})
    set(scope PUBLIC)
    target_link_libraries(${name} PRIVATE ${ARG_PRIVATE_DEPS})
    vio_set_warnings(${name})
  else()  # header-only module
    add_library(${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_include_directories(${name} ${scope}
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${name} ${scope} ${ARG_PUBLIC_DEPS})
  add_library(vio::${name} ALIAS ${name})
  install(TARGETS ${name} EXPORT vioTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# A command-line tool in tools/: gflags and glog live only here.
function(vio_add_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} gflags glog::glog)
  vio_set_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

add_subdirectory(vio_core)
add_subdirectory(frontend)
add_subdirectory(initializer)
add_subdirectory(backend)
add_subdirectory(tools)

if(VIO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

install(EXPORT vioTargets NAMESPACE vio:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vio)
configure_package_config_file(cmake/vioConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vioConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vio)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vioConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vioConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/vioConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vio)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vio/configs)
