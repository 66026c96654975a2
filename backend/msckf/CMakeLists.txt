# The multi-camera MSCKF (Eckenhoff, Geneva & Huang): vio_core and Eigen only (no Ceres, no frontend,
# no initializer).
file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
vio_add_library(backend_msckf SOURCES ${SOURCES} PUBLIC_DEPS vio_core)
