# Dataset, trajectory, CSV, JSON and YAML I/O: what the tools and the simulator read and write.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER IO_SOURCES EXCLUDE REGEX ".*/options_[a-z_]+\\.cc$")
find_package(Threads REQUIRED)  # ImagePrefetcher's worker
vio_add_library(vio_io SOURCES ${IO_SOURCES} PUBLIC_DEPS vio_core yaml-cpp ${OpenCV_LIBS} Threads::Threads)

# YAML mapping of each module's options (vio/io/options_<module>.h): kept apart so that reading a
# dataset does not pull in the estimator modules.
file(GLOB OPTIONS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/options_*.cc)
vio_add_library(vio_options SOURCES ${OPTIONS_SOURCES} PUBLIC_DEPS vio_io frontend initializer backend_pipeline)
