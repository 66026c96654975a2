# vio_track: runs the frontend alone on an EuRoC sequence (stats, drawings, timing benchmark).
vio_add_tool(vio_track SOURCES vio_track_main.cc DEPS vio_options vio_sim ${OpenCV_LIBS})
