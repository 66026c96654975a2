# The pipeline test scores its trajectory with the evaluation library (ATE after SE(3) alignment).
vio_add_gtest(${CMAKE_CURRENT_SOURCE_DIR}/pipeline_test.cc LIBS backend_pipeline vio_options vio_sim vio_eval)
vio_add_gtest(${CMAKE_CURRENT_SOURCE_DIR}/pipeline_multicam_test.cc LIBS backend_pipeline vio_sim)
