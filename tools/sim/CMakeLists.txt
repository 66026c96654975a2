# Simulator: EuRoC-format synthetic sequences with rendered images and known calibration.
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER SIM_SOURCES EXCLUDE REGEX ".*_main\\.cc$")
# The renderer's per-pixel selects are if-converted (hence vectorized) only when floating-point
# operations may be assumed not to trap; the code never enables FP exceptions.
set_source_files_properties(src/render.cc PROPERTIES
  COMPILE_OPTIONS "$<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-fno-trapping-math>")
vio_add_library(vio_sim SOURCES ${SIM_SOURCES} PUBLIC_DEPS vio_core vio_io frontend ${OpenCV_LIBS})

vio_add_tool(vio_sim_cli SOURCES src/vio_sim_main.cc DEPS vio_sim)
set_target_properties(vio_sim_cli PROPERTIES OUTPUT_NAME vio_sim)
vio_add_tool(vio_sim_bench SOURCES src/vio_sim_bench_main.cc DEPS vio_sim)
