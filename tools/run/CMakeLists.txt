# vio_run: the whole pipeline (frontend, initializer, estimator) on an EuRoC sequence, with
# trajectory, calibration, timing and evaluation outputs. Its recorder and files (vio_run_outputs)
# are shared with vio_mavlink.
vio_add_library(vio_run_outputs SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/run_outputs.cc
                PUBLIC_DEPS vio_io backend_pipeline)
vio_add_tool(vio_run SOURCES vio_run_main.cc DEPS vio_run_outputs vio_options vio_eval vio_sim backend_pipeline vio_runtime
             ${OpenCV_LIBS})
