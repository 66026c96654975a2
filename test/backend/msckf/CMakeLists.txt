file(GLOB TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(t ${TESTS})
  vio_add_gtest(${t} LIBS backend_msckf vio_options vio_sim vio_estimator_sim_harness)
endforeach()
