#include "solver/residual_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

namespace {

// The value of rank `rank` (0-based, ascending) among f(values): bucket them between their
// extremes, find the bucket that holds the rank, and select within it. Exact, in linear
// passes without a copy of the values; std::nth_element on a copy of a million values takes
// several times longer, and this runs for every method's residuals.
template <typename F>
double Select(const std::vector<double>& values, std::size_t rank, F f) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (double v : values) {
    lo = std::min(lo, f(v));
    hi = std::max(hi, f(v));
  }
  if (!(hi > lo)) return lo;
  constexpr int kBuckets = 4096;
  const double scale = kBuckets / (hi - lo);
  auto bucket_of = [&](double v) {
    return std::min(kBuckets - 1, static_cast<int>((f(v) - lo) * scale));
  };
  std::vector<std::size_t> counts(kBuckets, 0);
  for (double v : values) ++counts[bucket_of(v)];
  std::size_t below = 0;
  int bucket = 0;
  while (below + counts[bucket] <= rank) below += counts[bucket++];
  std::vector<double> inside;
  inside.reserve(counts[bucket]);
  for (double v : values) {
    if (bucket_of(v) == bucket) inside.push_back(f(v));
  }
  std::nth_element(inside.begin(), inside.begin() + (rank - below), inside.end());
  return inside[rank - below];
}

std::size_t NearestRankIndex(std::size_t n, double fraction) {
  return static_cast<std::size_t>(std::ceil(fraction * n)) - 1;
}

}  // namespace

double NearestRank(const std::vector<double>& values, double fraction) {
  if (values.empty()) return 0.0;
  return Select(values, NearestRankIndex(values.size(), fraction), [](double v) { return v; });
}

ResidualStats ComputeResidualStats(const std::vector<double>& residuals_ut, double radius_ut) {
  ResidualStats stats;
  const std::size_t n = residuals_ut.size();
  stats.count = n;
  if (n == 0) return stats;
  double sum = 0.0;
  double sum_squares = 0.0;
  for (double r : residuals_ut) {
    sum += r;
    sum_squares += r * r;
    stats.max_abs_ut = std::max(stats.max_abs_ut, std::abs(r));
  }
  stats.mean_ut = sum / n;
  stats.rms_ut = std::sqrt(sum_squares / n);
  // Two-pass variance: the one-pass form loses every digit when the mean dominates.
  double sum_centered = 0.0;
  for (double r : residuals_ut) sum_centered += (r - stats.mean_ut) * (r - stats.mean_ut);
  stats.stddev_ut = std::sqrt(sum_centered / n);
  stats.p95_abs_ut =
      Select(residuals_ut, NearestRankIndex(n, 0.95), [](double v) { return std::abs(v); });
  stats.rms_percent = radius_ut > 0.0 ? 100.0 * stats.rms_ut / radius_ut : 0.0;
  return stats;
}

}  // namespace ironfit
