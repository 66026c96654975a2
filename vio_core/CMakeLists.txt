# Pure maths core: Eigen (and glog for CHECKs) only; no file I/O.
file(GLOB VIO_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
vio_add_library(vio_core SOURCES ${VIO_CORE_SOURCES} PUBLIC_DEPS Eigen3::Eigen glog::glog)
