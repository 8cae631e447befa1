#include "solver/residual_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/parallel_for.h"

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

struct Partial {
  double sum = 0.0;          // Σ (r − shift)
  double sum_squares = 0.0;  // Σ (r − shift)²
  double max_abs = 0.0;
};

// The value of rank `rank` (0-based, ascending) among |values|: bucket them between 0 and their
// largest, find the bucket that holds the rank, and select within it. Exact, in two parallel
// passes without a copy; std::nth_element on a copy of a million values takes several times
// longer, and this runs for every method's residuals.
double SelectAbs(const std::vector<double>& values, std::size_t rank, double max_abs, int threads) {
  if (!(max_abs > 0.0)) return 0.0;
  if (!std::isfinite(max_abs)) {
    // Buckets need a finite range; an overflowed residual takes the plain selection.
    std::vector<double> abs_values;
    abs_values.reserve(values.size());
    for (double v : values) abs_values.push_back(std::abs(v));
    std::nth_element(abs_values.begin(), abs_values.begin() + rank, abs_values.end());
    return abs_values[rank];
  }
  constexpr int kBuckets = 4096;
  const double scale = kBuckets / max_abs;
  auto bucket_of = [scale](double v) {
    return std::min(kBuckets - 1, static_cast<int>(std::abs(v) * scale));
  };
  const int workers = ParallelForThreads(values.size(), threads);
  std::vector<std::vector<std::size_t>> counts(workers, std::vector<std::size_t>(kBuckets, 0));
  ParallelFor(values.size(), threads, [&](int t, std::size_t begin, std::size_t end) {
    std::vector<std::size_t>& c = counts[t];
    for (std::size_t i = begin; i < end; ++i) ++c[bucket_of(values[i])];
  });
  std::size_t below = 0;
  int bucket = 0;
  for (;; ++bucket) {
    std::size_t in_bucket = 0;
    for (const auto& c : counts) in_bucket += c[bucket];
    if (below + in_bucket > rank || bucket == kBuckets - 1) break;
    below += in_bucket;
  }
  std::vector<double> inside;
  for (double v : values) {
    if (bucket_of(v) == bucket) inside.push_back(std::abs(v));
  }
  const std::size_t k = std::min(rank - below, inside.size() - 1);
  std::nth_element(inside.begin(), inside.begin() + k, inside.end());
  return inside[k];
}

}  // namespace

double NearestRank(const std::vector<double>& values, double fraction) {
  if (values.empty()) return 0.0;
  std::vector<double> sorted = values;
  const std::size_t rank = static_cast<std::size_t>(std::ceil(fraction * sorted.size())) - 1;
  std::nth_element(sorted.begin(), sorted.begin() + rank, sorted.end());
  return sorted[rank];
}

ResidualStats ComputeResidualStats(const std::vector<double>& residuals_ut, double radius_ut,
                                   int threads) {
  ResidualStats stats;
  const std::size_t n = residuals_ut.size();
  stats.count = n;
  if (n == 0) return stats;
  // Sums of r − shift with a shift near the mean: the one-pass variance then keeps its
  // digits even when the mean dominates, as it does for the raw cloud's residuals.
  const double shift = residuals_ut[n / 2];
  const int workers = ParallelForThreads(n, threads);
  std::vector<Partial> partials(workers);
  ParallelFor(n, threads, [&](int t, std::size_t begin, std::size_t end) {
    Partial p;
    for (std::size_t i = begin; i < end; ++i) {
      const double d = residuals_ut[i] - shift;
      p.sum += d;
      p.sum_squares += d * d;
      const double a = std::abs(residuals_ut[i]);
      p.max_abs = a > p.max_abs || std::isnan(a) ? a : p.max_abs;  // A NaN is kept, not lost.
    }
    partials[t] = p;
  });
  Partial total;
  for (const Partial& p : partials) {
    total.sum += p.sum;
    total.sum_squares += p.sum_squares;
    total.max_abs = p.max_abs > total.max_abs || std::isnan(p.max_abs) ? p.max_abs : total.max_abs;
  }
  const double mean_shifted = total.sum / n;
  const double variance = std::max(0.0, total.sum_squares / n - mean_shifted * mean_shifted);
  stats.mean_ut = shift + mean_shifted;
  stats.stddev_ut = std::sqrt(variance);
  stats.rms_ut = std::sqrt(variance + stats.mean_ut * stats.mean_ut);
  stats.max_abs_ut = total.max_abs;
  // Nearest rank: the smallest value with at least 95 % of the samples at or below it.
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.95 * n)) - 1;
  stats.p95_abs_ut = SelectAbs(residuals_ut, rank, total.max_abs, threads);
  stats.rms_percent = radius_ut > 0.0 ? 100.0 * stats.rms_ut / radius_ut : 0.0;
  return stats;
}

}  // namespace ironfit
