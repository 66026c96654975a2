# The C API (vio/c/vio.h) over vio::Runtime: reads the YAML options and the sensor.yaml files, so
# it lives with the I/O in tools/.
vio_add_library(vio_c SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/vio_c.cc PUBLIC_DEPS vio_runtime PRIVATE_DEPS vio_options vio_io)
