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
# Vectorised per-sample loops (ellipsoid_cost.cc, and Summarize in imu_calibration.cc):
# -fopenmp-simd enables only the simd pragmas, without OpenMP's runtime; -fno-math-errno lets
# sqrt be a vector instruction (no errno is read here).
set_source_files_properties(ellipsoid_cost.cc imu_calibration.cc PROPERTIES COMPILE_OPTIONS
                            "-fopenmp-simd;-fno-math-errno")
