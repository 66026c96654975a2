# ctest script: runs the vio_eval executable on the reference pair in <shared data>/reference_estimates
# (an OpenVINS estimate of EuRoC V1_01 against its vicon2gt ground truth) and checks the SE(3) ATE
# RMSE that evo_ape reports for the same files (0.052102 m, ../shared/data/README.md).
#
#   cmake -DVIO_EVAL=<vio_eval> -DDATA_DIR=<shared data> -P eval_cli_reference_test.cmake
#
# The environment's VIO_DATA_DIR overrides DATA_DIR, as for the gtest suites (test/test_util.h).
# Without the data the script prints "VIO_SKIP: ..." (the test's SKIP_REGULAR_EXPRESSION), unless
# VIO_REQUIRE_SHARED_DATA=1, where missing data is an error.

if(DEFINED ENV{VIO_DATA_DIR} AND NOT "$ENV{VIO_DATA_DIR}" STREQUAL "")
  set(DATA_DIR "$ENV{VIO_DATA_DIR}")
endif()
set(gt "${DATA_DIR}/reference_estimates/V101_gt.txt")
set(estimate "${DATA_DIR}/reference_estimates/V101_openvins.txt")
if(NOT EXISTS "${DATA_DIR}/README.md" OR NOT EXISTS "${gt}" OR NOT EXISTS "${estimate}")
  if("$ENV{VIO_REQUIRE_SHARED_DATA}" STREQUAL "1")
    message(FATAL_ERROR "no shared data at ${DATA_DIR} (reference_estimates/V101_gt.txt, V101_openvins.txt)")
  endif()
  message("VIO_SKIP: no shared data at ${DATA_DIR}")
  return()
endif()

execute_process(COMMAND "${VIO_EVAL}" --groundtruth "${gt}" --estimate "${estimate}" --align se3
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "vio_eval exited with ${rc}: ${err}")
endif()
if(NOT out MATCHES "alignment: se3 ")
  message(FATAL_ERROR "vio_eval did not report an SE(3) alignment")
endif()
if(NOT out MATCHES "ATE translation \\[m\\] +([0-9.]+) ")
  message(FATAL_ERROR "vio_eval printed no 'ATE translation [m]' row")
endif()
set(rmse "${CMAKE_MATCH_1}")
# 0.0521 to four decimals: evo gives 0.052102.
if(rmse LESS 0.05205 OR NOT rmse LESS 0.05215)
  message(FATAL_ERROR "ATE translation RMSE ${rmse} m, expected 0.0521 m (evo_ape: 0.052102)")
endif()
message("ATE translation RMSE ${rmse} m (expected 0.0521 m)")
