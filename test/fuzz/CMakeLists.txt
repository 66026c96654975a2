# libFuzzer harnesses (<name>_fuzz.cc, one LLVMFuzzerTestOneInput each) and their replays.
# Every build makes <name>_fuzz_replay (the harness with replay_main.cc) and a ctest that replays
# regressions/<name>/ (inputs that once crashed) and seeds/<name>/ (hand-written seeds) through it.
# With VIO_FUZZ=ON (clang) it also makes the libFuzzer executables <name>_fuzz (scripts/fuzz.sh).

# harness name -> the libraries it exercises
set(VIO_FUZZ_HARNESSES euroc_csv sensor_yaml options_yaml timeshift trajectory pipeline_input)
set(euroc_csv_LIBS vio_io)
set(sensor_yaml_LIBS vio_io)
set(options_yaml_LIBS vio_options)
set(timeshift_LIBS vio_io)
set(trajectory_LIBS vio_io)
set(pipeline_input_LIBS backend_pipeline)
# CI builds, replays (label sanitize_ci, scripts/test_sanitize.sh --ci) and fuzzes (scripts/fuzz.sh)
# every one of them.

if(VIO_FUZZ)
  add_custom_target(fuzz_harnesses)
endif()
add_library(vio_fuzz_replay_main STATIC replay_main.cc)
vio_set_warnings(vio_fuzz_replay_main)
foreach(h ${VIO_FUZZ_HARNESSES})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${h}_fuzz.cc)
  add_executable(${h}_fuzz_replay ${src})
  target_link_libraries(${h}_fuzz_replay PRIVATE ${${h}_LIBS} vio_fuzz_replay_main)
  vio_set_warnings(${h}_fuzz_replay)
  add_test(NAME fuzz_replay_${h}
    COMMAND ${h}_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${h} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${h})
  # ctest -L sanitize matches sanitize_ci too
  set_tests_properties(fuzz_replay_${h} PROPERTIES LABELS "fuzz_replay;sanitize_ci")
  add_dependencies(sanitize_ci_subset ${h}_fuzz_replay)
  add_dependencies(sanitize_subset ${h}_fuzz_replay)
  if(VIO_FUZZ)
    add_executable(${h}_fuzz ${src})
    target_link_libraries(${h}_fuzz PRIVATE ${${h}_LIBS})
    target_link_options(${h}_fuzz PRIVATE -fsanitize=fuzzer)
    vio_set_warnings(${h}_fuzz)
    add_dependencies(fuzz_harnesses ${h}_fuzz)
  endif()
endforeach()
