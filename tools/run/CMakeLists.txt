# vio_run: the whole pipeline (frontend, initializer, estimator) on an EuRoC sequence, with
# trajectory, calibration, timing and evaluation outputs.
vio_add_tool(vio_run SOURCES vio_run_main.cc DEPS vio_options vio_eval vio_sim backend_pipeline ${OpenCV_LIBS})
