add_library(ironfit_solver
  firmware_formula.cc
  imu_calibration.cc
  minmax.cc
  residual_stats.cc
)
target_link_libraries(ironfit_solver PUBLIC ironfit_common Eigen3::Eigen)
