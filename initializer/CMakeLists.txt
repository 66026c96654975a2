file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
vio_add_library(initializer SOURCES ${SOURCES} PUBLIC_DEPS vio_core Ceres::ceres ${OpenCV_LIBS})
