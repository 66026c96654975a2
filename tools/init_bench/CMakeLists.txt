# vio_init_bench: the initializer alone from many start times and time shifts, with errors at hand-off.
vio_add_tool(vio_init_bench SOURCES vio_init_bench_main.cc DEPS vio_options vio_io vio_sim initializer ${OpenCV_LIBS})
