#include "solver/residual_stats.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/parallel_for.h"
#include "solver/select_nth.h"
#include "solver/vector_clones.h"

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

double NearestRank(const std::vector<double>& values, double fraction) {
  if (values.empty()) return 0.0;
  std::vector<double> sorted = values;
  const std::size_t rank = static_cast<std::size_t>(std::ceil(fraction * sorted.size())) - 1;
  SelectNth(sorted.begin(), sorted.begin() + rank, sorted.end());
  return sorted[rank];
}

namespace {

// The nearest rank of the 95th percentile among n values (0-based, ascending).
std::size_t P95Rank(std::size_t n) { return static_cast<std::size_t>(std::ceil(0.95 * n)) - 1; }

}  // namespace

PercentileWindow GuessP95Window(std::vector<double> abs_subsample) {
  PercentileWindow window;
  const std::size_t m = abs_subsample.size();
  if (m == 0) return window;
  const auto rank = [m](double fraction) {
    return std::min(m - 1, static_cast<std::size_t>(std::floor(fraction * m)));
  };
  SelectTwo(abs_subsample.begin(), abs_subsample.begin() + rank(0.93),
            abs_subsample.begin() + rank(0.97), abs_subsample.end());
  window.low = abs_subsample[rank(0.93)];
  window.high = abs_subsample[rank(0.97)];
  return window;
}

namespace {

struct Moments {
  double sum = 0.0, sum_squares = 0.0, max_abs = 0.0;
  std::size_t below = 0;
  int nan = 0;
};

// The sums of one call of Add, in a loop that vectorises (4 doubles wide with AVX2).
IRONFIT_VECTOR_CLONES Moments SumMoments(const double* residuals_ut, std::size_t n, double shift,
                                         double low) {
  double sum = 0.0, sum_squares = 0.0, max_abs = 0.0;
  std::size_t below = 0;
  int nan = 0;
#pragma omp simd reduction(+ : sum, sum_squares, nan, below) reduction(max : max_abs)
  for (std::size_t i = 0; i < n; ++i) {
    const double d = residuals_ut[i] - shift;
    sum += d;
    sum_squares += d * d;
    const double a = std::abs(residuals_ut[i]);
    max_abs = std::max(max_abs, a);
    nan += a != a;
    below += a < low;
  }
  return {sum, sum_squares, max_abs, below, nan};
}

}  // namespace

void ResidualAccumulator::Add(const double* residuals_ut, std::size_t n) {
  const Moments m = SumMoments(residuals_ut, n, shift_, window_.low);
  // The window's values, gathered without a branch per value: a few % of them are kept.
  constexpr std::size_t kBlock = 256;
  double kept[kBlock];
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t end = std::min(n, start + kBlock);
    std::size_t k = 0;
    for (std::size_t i = start; i < end; ++i) {
      const double a = std::abs(residuals_ut[i]);
      kept[k] = a;
      k += (a >= window_.low) & (a <= window_.high);
    }
    in_window_.insert(in_window_.end(), kept, kept + k);
  }
  sum_ += m.sum;
  sum_squares_ += m.sum_squares;
  max_abs_ = m.nan > 0 || std::isnan(max_abs_) ? std::numeric_limits<double>::quiet_NaN()
                                               : std::max(max_abs_, m.max_abs);
  count_ += n;
  below_window_ += m.below;
}

void ResidualAccumulator::Merge(const ResidualAccumulator& other) {
  sum_ += other.sum_;
  sum_squares_ += other.sum_squares_;
  max_abs_ = other.max_abs_ > max_abs_ || std::isnan(other.max_abs_) ? other.max_abs_ : max_abs_;
  count_ += other.count_;
  below_window_ += other.below_window_;
  in_window_.insert(in_window_.end(), other.in_window_.begin(), other.in_window_.end());
}

bool ResidualAccumulator::Finish(double radius_ut, ResidualStats* stats) const {
  *stats = ResidualStats();
  const std::size_t n = count_;
  stats->count = n;
  if (n == 0) return true;
  const double mean_shifted = sum_ / n;
  const double variance = std::max(0.0, sum_squares_ / n - mean_shifted * mean_shifted);
  stats->mean_ut = shift_ + mean_shifted;
  stats->stddev_ut = std::sqrt(variance);
  stats->rms_ut = std::sqrt(variance + stats->mean_ut * stats->mean_ut);
  stats->max_abs_ut = max_abs_;
  stats->rms_percent = radius_ut > 0.0 ? 100.0 * stats->rms_ut / radius_ut : 0.0;
  // Nearest rank: the smallest value with at least 95 % of the samples at or below it. Every
  // value below the window is smaller than every value in it, so it is the (rank − below)-th
  // within the window, if the window holds it.
  const std::size_t rank = P95Rank(n);
  if (rank < below_window_ || rank - below_window_ >= in_window_.size()) return false;
  std::vector<double> window = in_window_;
  stats->p95_abs_ut = SelectValue(&window, rank - below_window_);
  return true;
}

double AbsP95(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  std::vector<double> abs_values(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) abs_values[i] = std::abs(values[i]);
  return SelectValue(&abs_values, P95Rank(values.size()));
}

std::vector<Eigen::Vector3d> PercentileGuessSubsample(
    const std::vector<Eigen::Vector3d>& samples_ut, const std::vector<uint8_t>& excluded) {
  const std::size_t n = samples_ut.size();
  const std::size_t stride = std::max<std::size_t>(1, n / kPercentileGuessSamples);
  std::vector<Eigen::Vector3d> subsample;
  subsample.reserve(std::min(n, kPercentileGuessSamples + 1));
  for (std::size_t i = 0; i < n; i += stride) {
    if (excluded.empty() || !excluded[i]) subsample.push_back(samples_ut[i]);
  }
  return subsample;
}

ResidualStats ComputeResidualStats(const std::vector<double>& residuals_ut, double radius_ut,
                                   int threads) {
  const std::size_t n = residuals_ut.size();
  const double shift = n > 0 ? residuals_ut[n / 2] : 0.0;
  std::vector<double> subsample;
  const std::size_t stride = std::max<std::size_t>(1, n / kPercentileGuessSamples);
  for (std::size_t i = 0; i < n; i += stride) subsample.push_back(std::abs(residuals_ut[i]));
  const PercentileWindow window = GuessP95Window(std::move(subsample));
  const int workers = ParallelForThreads(n, threads);
  std::vector<ResidualAccumulator> partials(workers, ResidualAccumulator(shift, window));
  ParallelFor(n, threads, [&](int t, std::size_t begin, std::size_t end) {
    partials[t].Add(residuals_ut.data() + begin, end - begin);
  });
  for (int t = 1; t < workers; ++t) partials[0].Merge(partials[t]);
  ResidualStats stats;
  if (!partials[0].Finish(radius_ut, &stats)) stats.p95_abs_ut = AbsP95(residuals_ut);
  return stats;
}

}  // namespace ironfit
