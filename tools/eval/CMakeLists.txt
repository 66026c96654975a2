# Trajectory evaluation: association, alignment, ATE/RPE (library) and the vio_eval command.
file(GLOB SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
vio_add_library(vio_eval SOURCES ${SOURCES} PUBLIC_DEPS vio_io)

# The executable is called vio_eval like the library; the target name differs to avoid a clash.
vio_add_tool(vio_eval_cli SOURCES main.cc DEPS vio_eval)
set_target_properties(vio_eval_cli PROPERTIES OUTPUT_NAME vio_eval)
