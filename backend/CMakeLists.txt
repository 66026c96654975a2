# Everything after the frontend. Each estimator is its own target and depends on vio_core and
# Ceres only; the pipeline composes frontend, initializer and an estimator.
#   window/    the sliding-window estimator (target backend_window)
#   msckf/     the multi-camera MSCKF (target backend_msckf; vio_core and Eigen only)
#   pipeline/  VioPipeline and PipelineOptions (target backend_pipeline)
#   runtime/   vio::Runtime, the pipeline on a worker thread (target vio_runtime)
add_subdirectory(window)
add_subdirectory(msckf)
add_subdirectory(pipeline)
add_subdirectory(runtime)
