# msckf_nees: Monte-Carlo consistency (NEES of the IMU pose) of the MSCKF on the feature-level simulator.
vio_add_tool(msckf_nees SOURCES msckf_nees_main.cc DEPS backend_msckf vio_estimator_sim_harness)
