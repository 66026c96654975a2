find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per *_test.cc; LIBS are linked besides GTest; LABELS go to every test case (e.g.
# "threaded": the cases to run under ThreadSanitizer).
function(vio_add_gtest src)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} vio_test_util GTest::gtest GTest::gmock GTest::gtest_main)
  vio_set_warnings(${name})
  set(properties ENVIRONMENT "VIO_DATA_DIR=${VIO_SHARED_DATA_DIR}")
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

add_library(vio_test_util INTERFACE)
target_include_directories(vio_test_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(vio_test_util INTERFACE VIO_DEFAULT_DATA_DIR="${VIO_SHARED_DATA_DIR}")

file(GLOB TEST_AREAS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${TEST_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

add_test(NAME install_and_find_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_consumer_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_and_find_package PROPERTIES RUN_SERIAL TRUE)
