// The Ceres options every least-squares problem of ironfit solves with: dense QR (a few
// columns; the robust stage's screening solves take the normal equations, ellipsoid_solve.cc),
// tolerances far below any sensor's noise so that a fit stops at the optimum rather
// than near it, and no output of Ceres' own (glog's VLOG reports the stages).
#ifndef IRONFIT_SOLVER_SOLVER_OPTIONS_H_
#define IRONFIT_SOLVER_SOLVER_OPTIONS_H_

#include <ceres/ceres.h>

namespace ironfit {

inline ceres::Solver::Options TightSilentSolverOptions(int max_iterations, int threads = 1) {
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.num_threads = threads;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  return options;
}

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_SOLVER_OPTIONS_H_
