add_library(ironfit_solver
  calibration_error.cc
  coverage.cc
  ellipsoid_cost.cc
  ellipsoid_fit.cc
  ellipsoid_model.cc
  firmware_formula.cc
  imu_calibration.cc
  minmax.cc
  model_selection.cc
  residual_stats.cc
  sphere_directions.cc
  synthetic.cc
)
target_link_libraries(ironfit_solver PUBLIC ironfit_common Eigen3::Eigen Ceres::ceres glog::glog)
