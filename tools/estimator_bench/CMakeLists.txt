# The estimator on a feature-level simulated sequence (sim_run.h), shared by the benchmark and the
# estimator tests.
add_library(vio_estimator_sim_harness INTERFACE)
target_include_directories(vio_estimator_sim_harness INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vio_estimator_sim_harness INTERFACE backend_window vio_options vio_sim)

# vio_estimator_bench: the sliding-window estimator alone on a feature-level simulated sequence.
vio_add_tool(vio_estimator_bench SOURCES vio_estimator_bench_main.cc DEPS vio_estimator_sim_harness)
