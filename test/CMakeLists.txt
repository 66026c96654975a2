find_package(GTest REQUIRED)
include(GoogleTest)

# The suites that scripts/test_sanitize.sh builds and runs under ASan+UBSan (ctest label
# "sanitize", build target sanitize_subset): parsers, geometry, factors, marginalization, the
# tracker, the estimator's input handling, and (through the fuzz replays) the pipeline's input API.
# Not pipeline_test: its three end-to-end runs take 100-200 s each in Release on this loaded
# machine, about 12x that under ASan, past CI's budget (README, "Sanitizers").
set(VIO_SANITIZE_SUBSET
  camera_test imu_buffer_test imu_test pose_interpolation_test preintegration_test se3_test so3_test stats_test
  status_test
  csv_test dataset_player_test euroc_test image_prefetch_test timeshift_test yaml_util_test
  options_fields_test options_pipeline_test
  json_test trajectory_io_test
  affine_alignment_test corner_response_test feature_tracker_test
  sfm_test
  factors_test marginalization_test estimator_input_test pose_manifold_test)
# Its part that CI builds and runs (label "sanitize_ci" instead of "sanitize", target
# sanitize_ci_subset; .ci/run via scripts/test_sanitize.sh --ci): the suites that need only
# vio_core, vio_io and vio_eval, and the replays of every fuzz harness (test/fuzz). Chosen by compile
# cost: the test suites past these pull in Ceres and the estimator, most of the ASan compile time on a
# 2-core machine (README, "Sanitizers"); the fuzz harnesses over the options and the pipeline build
# those libraries under ASan anyway, not their test suites.
set(VIO_SANITIZE_CI_SUBSET
  camera_test imu_buffer_test imu_test pose_interpolation_test preintegration_test se3_test so3_test stats_test
  status_test
  csv_test dataset_player_test euroc_test image_prefetch_test timeshift_test yaml_util_test
  json_test trajectory_io_test)

# One executable per *_test.cc; LIBS are linked besides GTest; LABELS go to every test case (e.g.
# "threaded": the cases to run under ThreadSanitizer).
function(vio_add_gtest src)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} vio_test_util GTest::gtest GTest::gmock GTest::gtest_main)
  vio_set_warnings(${name})
  set(properties ENVIRONMENT "VIO_DATA_DIR=${VIO_SHARED_DATA_DIR}")
  set(labels ${ARG_LABELS})
  # One of the two: ctest -L sanitize (a regex) selects both, -L sanitize_ci only the CI part.
  if(name IN_LIST VIO_SANITIZE_CI_SUBSET)
    list(APPEND labels sanitize_ci)
  elseif(name IN_LIST VIO_SANITIZE_SUBSET)
    list(APPEND labels sanitize)
  endif()
  if("threaded" IN_LIST labels)
    add_dependencies(threaded_subset ${name})
  endif()
  if(labels)
    # gtest_discover_tests (CMake 3.25) passes a list's items on as separate properties and drops
    # escapes, so several labels become one, joined by "-": ctest -L takes a regex, so -L threaded
    # and -L sanitize_ci both select "threaded-sanitize_ci".
    string(REPLACE ";" "-" labels "${labels}")
    list(APPEND properties LABELS "${labels}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

add_library(vio_test_util INTERFACE)
target_include_directories(vio_test_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(vio_test_util INTERFACE VIO_DEFAULT_DATA_DIR="${VIO_SHARED_DATA_DIR}")

add_custom_target(sanitize_subset)  # the subsets' executables; test/fuzz adds its replays
add_custom_target(sanitize_ci_subset)
# The executables of the ctest label "threaded" (scripts/test_tsan.sh builds them under ThreadSanitizer).
add_custom_target(threaded_subset)

file(GLOB TEST_AREAS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${TEST_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

add_dependencies(sanitize_subset ${VIO_SANITIZE_SUBSET})
add_dependencies(sanitize_ci_subset ${VIO_SANITIZE_CI_SUBSET})

add_test(NAME install_and_find_package
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_consumer_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_and_find_package PROPERTIES RUN_SERIAL TRUE)
