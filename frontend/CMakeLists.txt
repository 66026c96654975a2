file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
vio_add_library(frontend SOURCES ${SOURCES} PUBLIC_DEPS vio_core ${OpenCV_LIBS})
# The per-pixel loops of the corner response vectorize only when sqrt need not set errno (the
# result of a square root is the same either way; nothing there reads errno).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/corner_response.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
