file(GLOB TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(t ${TESTS})
  vio_add_gtest(${t} LIBS frontend vio_options vio_sim)
endforeach()
