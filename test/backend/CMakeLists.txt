file(GLOB TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(t ${TESTS})
  vio_add_gtest(${t} LIBS backend vio_options vio_sim vio_estimator_sim_harness)
endforeach()
# The pipeline test scores its trajectory with the evaluation library (ATE after SE(3) alignment).
target_link_libraries(pipeline_test PRIVATE vio_eval)
