// Residual statistics against the reference sphere (interface.md): for each sample the
// residual is |calibrated_ut| − radius_ut.
#ifndef IRONFIT_SOLVER_RESIDUAL_STATS_H_
#define IRONFIT_SOLVER_RESIDUAL_STATS_H_

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "solver/calibration.h"

namespace ironfit {

struct ResidualStats {
  std::size_t count = 0;
  double rms_ut = 0.0;
  double mean_ut = 0.0;
  double stddev_ut = 0.0;  // Population (1/N) standard deviation: rms² = mean² + stddev².
  double max_abs_ut = 0.0;
  double p95_abs_ut = 0.0;   // Nearest-rank 95th percentile of |residual|.
  double rms_percent = 0.0;  // 100 · rms_ut / radius_ut.
};

// Residuals of the samples under the calibration, one per sample, in µT.
std::vector<double> SphereResiduals(const std::vector<Eigen::Vector3d>& samples_ut,
                                    const Calibration& calibration);

// The nearest-rank quantile: the smallest value with at least `fraction` of the values at or
// below it (0 for no values). By selection on a copy: the reference for the faster one inside
// ComputeResidualStats.
double NearestRank(const std::vector<double>& values, double fraction);

// Statistics of the residuals (all zero for none), on up to `threads` threads.
ResidualStats ComputeResidualStats(const std::vector<double>& residuals_ut, double radius_ut,
                                   int threads = 1);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_RESIDUAL_STATS_H_
