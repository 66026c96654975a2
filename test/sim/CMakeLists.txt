file(GLOB TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(t ${TESTS})
  vio_add_gtest(${t} LIBS vio_sim)
endforeach()
# The presets in configs/sim/ (an absolute path: __FILE__ may be relative under ccache's base_dir).
target_compile_definitions(sim_features_test PRIVATE VIO_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
target_compile_definitions(sim_imu_error_model_test PRIVATE VIO_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
target_compile_definitions(sim_two_camera_player_test PRIVATE VIO_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs")
