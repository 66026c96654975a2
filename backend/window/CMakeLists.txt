# The sliding-window estimator: vio_core and Ceres only (no frontend, no initializer).
file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
vio_add_library(backend_window SOURCES ${SOURCES} PUBLIC_DEPS vio_core Ceres::ceres)
