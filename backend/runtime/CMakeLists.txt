# vio::Runtime: a VioPipeline on a worker thread with bounded queues, callbacks and a health report
# (embedding on a companion computer); the C API over it is vio_c (backend/runtime/c).
find_package(Threads REQUIRED)
vio_add_library(vio_runtime SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/runtime.cc
                PUBLIC_DEPS backend_pipeline Threads::Threads)
