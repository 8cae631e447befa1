#include "solver/residual_stats.h"

#include <algorithm>
#include <cmath>

namespace ironfit {

std::vector<double> SphereResiduals(const std::vector<Eigen::Vector3d>& samples_ut,
                                    const Calibration& calibration) {
  std::vector<double> residuals;
  residuals.reserve(samples_ut.size());
  for (const Eigen::Vector3d& m : samples_ut) {
    residuals.push_back(calibration.Apply(m).norm() - calibration.radius_ut);
  }
  return residuals;
}

ResidualStats ComputeResidualStats(const std::vector<double>& residuals_ut, double radius_ut) {
  ResidualStats stats;
  const std::size_t n = residuals_ut.size();
  stats.count = n;
  if (n == 0) return stats;
  double sum = 0.0;
  double sum_squares = 0.0;
  std::vector<double> abs_residuals(n);
  for (std::size_t i = 0; i < n; ++i) {
    sum += residuals_ut[i];
    sum_squares += residuals_ut[i] * residuals_ut[i];
    abs_residuals[i] = std::abs(residuals_ut[i]);
  }
  stats.mean_ut = sum / n;
  stats.rms_ut = std::sqrt(sum_squares / n);
  // Two-pass variance: the one-pass form loses every digit when the mean dominates.
  double sum_centered = 0.0;
  for (double r : residuals_ut) sum_centered += (r - stats.mean_ut) * (r - stats.mean_ut);
  stats.stddev_ut = std::sqrt(sum_centered / n);
  stats.max_abs_ut = *std::max_element(abs_residuals.begin(), abs_residuals.end());
  // Nearest rank: the smallest value with at least 95 % of the samples at or below it.
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * n)) - 1;
  std::nth_element(abs_residuals.begin(), abs_residuals.begin() + rank, abs_residuals.end());
  stats.p95_abs_ut = abs_residuals[rank];
  stats.rms_percent = radius_ut > 0.0 ? 100.0 * stats.rms_ut / radius_ut : 0.0;
  return stats;
}

}  // namespace ironfit
