file(GLOB TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(t ${TESTS})
  vio_add_gtest(${t} LIBS vio_eval)
endforeach()

# The vio_eval command itself on the shared reference pair (skips without the shared data).
if(TARGET vio_eval_cli)
  add_test(NAME vio_eval_cli_reference_rmse
    COMMAND ${CMAKE_COMMAND} -DVIO_EVAL=$<TARGET_FILE:vio_eval_cli> -DDATA_DIR=${VIO_SHARED_DATA_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/eval_cli_reference_test.cmake)
  set_tests_properties(vio_eval_cli_reference_rmse PROPERTIES
    ENVIRONMENT "VIO_DATA_DIR=${VIO_SHARED_DATA_DIR}"
    SKIP_REGULAR_EXPRESSION "VIO_SKIP:")
endif()
