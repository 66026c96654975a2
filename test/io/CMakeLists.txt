file(GLOB TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(t ${TESTS})
  get_filename_component(name ${t} NAME_WE)
  set(labels "")
  if(name STREQUAL "image_prefetch_test")
    set(labels threaded)  # its decoding worker thread
  endif()
  vio_add_gtest(${t} LIBS vio_io LABELS ${labels})
endforeach()
