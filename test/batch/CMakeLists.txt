# tools/batch/vio_batch end to end on the local Snakemake engine (vio_batch_test.py says what it
# checks). Runs with the batch venv's Python (scripts/install_batch_deps.sh makes it).
set(VIO_BATCH_PYTHON "${PROJECT_SOURCE_DIR}/.venv/batch/bin/python" CACHE FILEPATH
    "Python of the batch tool's venv (scripts/install_batch_deps.sh)")
add_test(NAME vio_batch_end_to_end
  COMMAND ${VIO_BATCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vio_batch_test.py ${PROJECT_SOURCE_DIR}/tools/batch/vio_batch
          ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}/configs/sim/huang_circle.yaml
          ${PROJECT_SOURCE_DIR}/configs/euroc_mono.yaml)
# Two cores of its own: the batch runs two jobs at once.
set_tests_properties(vio_batch_end_to_end PROPERTIES TIMEOUT 300 PROCESSORS 2
  ENVIRONMENT "VIO_BATCH_PYTHON=${VIO_BATCH_PYTHON}")
