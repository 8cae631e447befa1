// Residual statistics against the reference sphere (docs/calibration-format.md): for each
// sample the
// residual is |calibrated_ut| − radius_ut.
#ifndef IRONFIT_SOLVER_RESIDUAL_STATS_H_
#define IRONFIT_SOLVER_RESIDUAL_STATS_H_

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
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

// Where the 95th percentile of |r| is expected: [low, high], from the nearest ranks 0.93 and
// 0.97 of a subsample's |r| (over 4,096 samples the rank 0.95 lies within ±0.0034 of the
// subsample's, so the window is about 6 of its standard deviations wide).
inline constexpr std::size_t kPercentileGuessSamples = 4096;
struct PercentileWindow {
  double low = 0.0;
  double high = 0.0;
};
PercentileWindow GuessP95Window(std::vector<double> abs_subsample);
// The samples such a window is guessed from: every stride-th (at most about
// kPercentileGuessSamples of them), less those flagged in `excluded` (none if it is empty).
std::vector<Eigen::Vector3d> PercentileGuessSubsample(
    const std::vector<Eigen::Vector3d>& samples_ut, const std::vector<uint8_t>& excluded);

// What ComputeResidualStats needs of each residual, gathered as the residuals are made, so that
// a pass that computes them needs no array of them: one accumulator per thread, merged, then
// Finish. For the exact 95th percentile it keeps only the |r| inside a window and counts those
// below it; when the percentile falls outside the window, Finish says so and the caller
// selects among all |r| (AbsNearestRank).
class ResidualAccumulator {
 public:
  // shift: any value near the mean (e.g. one residual), so that the one-pass variance keeps
  // its digits when the mean dominates, as it does for the raw cloud's residuals.
  ResidualAccumulator(double shift_ut, PercentileWindow window)
      : shift_(shift_ut), window_(window) {}

  // Adds n residuals; the sums live in registers for the length of the call.
  void Add(const double* residuals_ut, std::size_t n);
  // Adds another accumulator's residuals; both must have the same shift and window.
  void Merge(const ResidualAccumulator& other);
  // The statistics; false (p95 left 0) when the 95th percentile was not in the window.
  bool Finish(double radius_ut, ResidualStats* stats) const;
  std::size_t count() const { return count_; }

 private:
  double shift_;
  PercentileWindow window_;
  double sum_ = 0.0;          // Σ (r − shift)
  double sum_squares_ = 0.0;  // Σ (r − shift)²
  double max_abs_ = 0.0;
  std::size_t count_ = 0;
  std::size_t below_window_ = 0;   // |r| < window_.low
  std::vector<double> in_window_;  // |r| in [window_.low, window_.high]
};

// The nearest-rank 95th percentile of |values| (0 for none), by selection on a copy.
double AbsP95(const std::vector<double>& values);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_RESIDUAL_STATS_H_
