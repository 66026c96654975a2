# vio_timeshift: time-shifted copies of EuRoC sequences (logic in vio_io, vio/io/timeshift.h).
vio_add_tool(vio_timeshift SOURCES main.cc DEPS vio_io)
