# VioPipeline: frontend -> initializer -> an estimator (vio::Estimator: the sliding window or the MSCKF).
file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
vio_add_library(backend_pipeline SOURCES ${SOURCES} PUBLIC_DEPS vio_core frontend initializer backend_window backend_msckf)
