#include "solver/residual_stats.h"

#include <glog/logging.h>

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

double NearestRank(const std::vector<double>& values, double fraction) {
  if (values.empty()) return 0.0;
  std::vector<double> sorted = values;
  const std::size_t rank = static_cast<std::size_t>(std::ceil(fraction * sorted.size())) - 1;
  std::nth_element(sorted.begin(), sorted.begin() + rank, sorted.end());
  return sorted[rank];
}

void ResidualAccumulator::Add(const double* residuals_ut, std::size_t n) {
  double sum = 0.0, sum_squares = 0.0, max_abs = 0.0;
  int nan = 0;
#pragma omp simd reduction(+ : sum, sum_squares, nan) reduction(max : max_abs)
  for (std::size_t i = 0; i < n; ++i) {
    const double d = residuals_ut[i] - shift_;
    sum += d;
    sum_squares += d * d;
    const double a = std::abs(residuals_ut[i]);
    max_abs = std::max(max_abs, a);
    nan += a != a;
  }
  for (std::size_t i = 0; i < n; ++i) ++histogram_[Bin(std::abs(residuals_ut[i]))];
  sum_ += sum;
  sum_squares_ += sum_squares;
  max_abs_ = nan > 0 || std::isnan(max_abs_) ? std::numeric_limits<double>::quiet_NaN()
                                             : std::max(max_abs_, max_abs);
  count_ += n;
}

void ResidualAccumulator::Merge(const ResidualAccumulator& other) {
  sum_ += other.sum_;
  sum_squares_ += other.sum_squares_;
  max_abs_ = other.max_abs_ > max_abs_ || std::isnan(other.max_abs_) ? other.max_abs_ : max_abs_;
  count_ += other.count_;
  for (int bin = 0; bin < kBins; ++bin) histogram_[bin] += other.histogram_[bin];
}

namespace {

// The nearest rank of the 95th percentile among n values (0-based, ascending).
std::size_t P95Rank(std::size_t n) { return static_cast<std::size_t>(std::ceil(0.95 * n)) - 1; }

}  // namespace

int ResidualAccumulator::P95Bin() const {
  if (count_ == 0) return 0;
  const std::size_t rank = P95Rank(count_);
  std::size_t below = 0;
  int bin = 0;
  for (; bin < kBins - 1 && below + histogram_[bin] <= rank; ++bin) below += histogram_[bin];
  return bin;
}

ResidualStats ResidualAccumulator::Finish(std::vector<double> abs_in_p95_bin,
                                          double radius_ut) const {
  ResidualStats stats;
  const std::size_t n = count_;
  stats.count = n;
  if (n == 0) return stats;
  const double mean_shifted = sum_ / n;
  const double variance = std::max(0.0, sum_squares_ / n - mean_shifted * mean_shifted);
  stats.mean_ut = shift_ + mean_shifted;
  stats.stddev_ut = std::sqrt(variance);
  stats.rms_ut = std::sqrt(variance + stats.mean_ut * stats.mean_ut);
  stats.max_abs_ut = max_abs_;
  stats.rms_percent = radius_ut > 0.0 ? 100.0 * stats.rms_ut / radius_ut : 0.0;
  // Nearest rank: the smallest value with at least 95 % of the samples at or below it. The
  // values in lower bins are all smaller, so it is the (rank − below)-th within the bin.
  const int bin = P95Bin();
  std::size_t below = 0;
  for (int b = 0; b < bin; ++b) below += histogram_[b];
  CHECK_EQ(abs_in_p95_bin.size(), histogram_[bin]) << "not the values of the 95th percentile bin";
  const std::size_t k = P95Rank(n) - below;
  std::nth_element(abs_in_p95_bin.begin(), abs_in_p95_bin.begin() + k, abs_in_p95_bin.end());
  stats.p95_abs_ut = abs_in_p95_bin[k];
  return stats;
}

ResidualStats ComputeResidualStats(const std::vector<double>& residuals_ut, double radius_ut,
                                   int threads) {
  const std::size_t n = residuals_ut.size();
  const double shift = n > 0 ? residuals_ut[n / 2] : 0.0;
  const int workers = ParallelForThreads(n, threads);
  std::vector<ResidualAccumulator> partials(workers, ResidualAccumulator(shift));
  ParallelFor(n, threads, [&](int t, std::size_t begin, std::size_t end) {
    partials[t].Add(residuals_ut.data() + begin, end - begin);
  });
  for (int t = 1; t < workers; ++t) partials[0].Merge(partials[t]);
  // The values of the percentile's bin, gathered in parallel: exact, without a copy of all
  // values (std::nth_element on a copy of a million takes several times longer).
  const int bin = partials[0].P95Bin();
  std::vector<std::vector<double>> in_bin(workers);
  ParallelFor(n, threads, [&](int t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const double a = std::abs(residuals_ut[i]);
      if (ResidualAccumulator::Bin(a) == bin) in_bin[t].push_back(a);
    }
  });
  for (int t = 1; t < workers; ++t)
    in_bin[0].insert(in_bin[0].end(), in_bin[t].begin(), in_bin[t].end());
  return partials[0].Finish(std::move(in_bin[0]), radius_ut);
}

}  // namespace ironfit
