# The runtime's worker thread, queues and callbacks (label "threaded": run these under ThreadSanitizer).
vio_add_gtest(${CMAKE_CURRENT_SOURCE_DIR}/runtime_test.cc LIBS vio_runtime vio_sim LABELS threaded)
# Two-stage pipelining on rendered images: the frontend thread against the one-thread run.
vio_add_gtest(${CMAKE_CURRENT_SOURCE_DIR}/pipelined_runtime_test.cc LIBS vio_runtime vio_sim LABELS threaded)
