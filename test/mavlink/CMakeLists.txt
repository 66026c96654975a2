# vio_mavlink's frame change and encoder, and the loopback test: vio_mavlink on a rendered
# sequence, a pymavlink receiver decoding every message. Only when vio_mavlink is built (its venv).
if(NOT TARGET vio_mavlink)
  return()
endif()
vio_add_gtest(${CMAKE_CURRENT_SOURCE_DIR}/odometry_test.cc LIBS vio_mavlink_odometry)
add_test(NAME vio_mavlink_loopback
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vio_mavlink_loopback_test.sh $<TARGET_FILE:vio_sim_cli>
          $<TARGET_FILE:vio_mavlink> ${PROJECT_SOURCE_DIR}/configs/sim/huang_circle.yaml
          ${PROJECT_SOURCE_DIR}/configs/batch/uncapped_solver.yaml ${VIO_MAVLINK_PYTHON}
          ${CMAKE_CURRENT_SOURCE_DIR}/mavlink_receiver.py)
set_tests_properties(vio_mavlink_loopback PROPERTIES TIMEOUT 300 LABELS threaded)
add_dependencies(threaded_subset vio_sim_cli vio_mavlink)
