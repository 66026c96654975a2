# vio_mavlink: the runtime's odometry as MAVLink 2 ODOMETRY over UDP. The MAVLink C headers are
# generated at build time into the build tree by pymavlink's mavgen from the venv that
# scripts/install_mavlink_deps.sh makes; without that venv, vio_mavlink and its tests are skipped.
set(VIO_MAVLINK_PYTHON "${PROJECT_SOURCE_DIR}/.venv/mavlink/bin/python" CACHE FILEPATH
    "Python with pymavlink (scripts/install_mavlink_deps.sh makes it)")
if(NOT EXISTS "${VIO_MAVLINK_PYTHON}")
  message(STATUS "vio_mavlink skipped: no ${VIO_MAVLINK_PYTHON} (run scripts/install_mavlink_deps.sh)")
  return()
endif()

set(mavlink_dir ${CMAKE_CURRENT_BINARY_DIR}/mavlink_c)
add_custom_command(
  OUTPUT ${mavlink_dir}/common/mavlink.h ${mavlink_dir}/generator.txt
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/generate_mavlink_headers.sh ${VIO_MAVLINK_PYTHON} ${mavlink_dir}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/generate_mavlink_headers.sh ${PROJECT_SOURCE_DIR}/tools/mavlink/requirements.txt
  COMMENT "Generating the MAVLink 2 C headers (common dialect) with pymavlink's mavgen")
add_custom_target(vio_mavlink_headers DEPENDS ${mavlink_dir}/common/mavlink.h)

vio_add_library(vio_mavlink_odometry SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/odometry.cc PUBLIC_DEPS vio_core)
add_dependencies(vio_mavlink_odometry vio_mavlink_headers)
# The generated headers are third-party code: SYSTEM, so that our warnings do not apply to them.
target_include_directories(vio_mavlink_odometry SYSTEM PRIVATE ${mavlink_dir})

vio_add_tool(vio_mavlink SOURCES vio_mavlink_main.cc
             DEPS vio_mavlink_odometry vio_runtime vio_run_outputs vio_options vio_io ${OpenCV_LIBS})
