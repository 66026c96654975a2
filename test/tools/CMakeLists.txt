# End to end: vio_sim renders a short sequence, vio_run runs the whole pipeline on it, and the
# script checks the output files and the accuracy in summary.json.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME vio_run_end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vio_run_end_to_end_test.sh $<TARGET_FILE:vio_sim_cli> $<TARGET_FILE:vio_run>
          ${PROJECT_SOURCE_DIR}/configs/sim/huang_circle.yaml ${PROJECT_SOURCE_DIR}/configs/euroc_mono.yaml
          ${Python3_EXECUTABLE})
set_tests_properties(vio_run_end_to_end PROPERTIES TIMEOUT 300)

# Two vio_run processes (prefetch thread on / off, different malloc settings, the uncapped config or
# --max_solver_time_s 0) on one rendered sequence give byte-identical outputs; so do one thread with
# --frontend_prediction_lag 12 and two (--pipeline_threads 2).
add_test(NAME vio_run_determinism
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vio_run_determinism_test.sh $<TARGET_FILE:vio_sim_cli> $<TARGET_FILE:vio_run>
          ${PROJECT_SOURCE_DIR}/configs/sim/huang_circle.yaml ${PROJECT_SOURCE_DIR}/configs/batch/uncapped_solver.yaml)
set_tests_properties(vio_run_determinism PROPERTIES TIMEOUT 600)

# vio_faults writes degraded copies of a rendered sequence (IMU gap, NaN / saturated bursts, bad
# rows, corrupt and missing PNGs); vio_run must count every fault and recover.
add_test(NAME vio_faults_end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vio_faults_test.sh $<TARGET_FILE:vio_sim_cli> $<TARGET_FILE:vio_faults>
          $<TARGET_FILE:vio_run> ${PROJECT_SOURCE_DIR}/configs/sim/huang_circle.yaml
          ${PROJECT_SOURCE_DIR}/configs/batch/uncapped_solver.yaml ${Python3_EXECUTABLE})
set_tests_properties(vio_faults_end_to_end PROPERTIES TIMEOUT 900)
