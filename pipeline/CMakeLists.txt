# What a command does, once, for the command line and the service alike.
add_library(ironfit_pipeline
  calibration_run.cc
  fit_parameters.cc
  imu_samples.cc
)
target_link_libraries(ironfit_pipeline PUBLIC ironfit_report ironfit_io)
