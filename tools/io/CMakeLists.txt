# Dataset, trajectory and configuration I/O (used by the tools and by embedders who want YAML configs).
file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
vio_add_library(vio_io SOURCES ${SOURCES}
  PUBLIC_DEPS vio_core frontend initializer backend yaml-cpp ${OpenCV_LIBS})
