add_library(ironfit_solver
  accel_alignment.cc
  calibration_error.cc
  chunk_loss.cc
  coverage.cc
  direction_uncertainty.cc
  ellipsoid_cost.cc
  ellipsoid_fit.cc
  ellipsoid_model.cc
  ellipsoid_solve.cc
  firmware_formula.cc
  firmware_judgement.cc
  imu_calibration.cc
  method_summaries.cc
  minmax.cc
  quality_gates.cc
  model_selection.cc
  positive_definite.cc
  residual_stats.cc
  robust_loss.cc
  robust_start.cc
  select_nth.cc
  sample_spacing.cc
  rms_causes.cc
  stuck_axis.cc
  sphere_directions.cc
  synthetic.cc
)
target_link_libraries(ironfit_solver PUBLIC ironfit_common Eigen3::Eigen Ceres::ceres glog::glog)
# Vectorised per-sample loops:
# -fopenmp-simd enables only the simd pragmas, without OpenMP's runtime; -fno-math-errno lets
# sqrt be a vector instruction (no errno is read here).
set_source_files_properties(ellipsoid_cost.cc residual_stats.cc robust_start.cc PROPERTIES COMPILE_OPTIONS
                            "-fopenmp-simd;-fno-math-errno")
# -fno-trapping-math lets GCC if-convert the coverage cell's comparisons (no FP exception is
# ever tested here), without which that loop does not vectorise.
set_source_files_properties(method_summaries.cc firmware_judgement.cc sphere_directions.cc
                            direction_uncertainty.cc chunk_loss.cc
                            PROPERTIES COMPILE_OPTIONS
                            "-fopenmp-simd;-fno-math-errno;-fno-trapping-math")
