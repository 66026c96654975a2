# vio_faults: degraded copies of EuRoC sequences (dropped frames, IMU gaps, bad rows and images).
vio_add_tool(vio_faults SOURCES vio_faults_main.cc DEPS vio_io ${OpenCV_LIBS})
