// Residual statistics against the reference sphere (interface.md): for each sample the
// residual is |calibrated_ut| − radius_ut.
#ifndef IRONFIT_SOLVER_RESIDUAL_STATS_H_
#define IRONFIT_SOLVER_RESIDUAL_STATS_H_

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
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

// What ComputeResidualStats needs of each residual, gathered as the residuals are made, so that
// a pass that computes them needs no array of them: one accumulator per thread, merged; then
// the values |r| that fall in P95Bin() (a second pass, which may compute them again) for
// Finish, which selects the exact 95th percentile among them.
class ResidualAccumulator {
 public:
  // A histogram of |r| by the leading bits of its binary representation, which order like the
  // values for non-negative doubles: each bin spans 1/8 of an octave, whatever the scale.
  static constexpr int kBins = 1 << 14;

  // shift: any value near the mean (e.g. one residual), so that the one-pass variance keeps
  // its digits when the mean dominates, as it does for the raw cloud's residuals.
  explicit ResidualAccumulator(double shift_ut = 0.0) : shift_(shift_ut), histogram_(kBins, 0) {}

  // Adds n residuals; the sums live in registers for the length of the call.
  void Add(const double* residuals_ut, std::size_t n);
  // Adds another accumulator's residuals; both must have been made with the same shift.
  void Merge(const ResidualAccumulator& other);
  // The bin (of Bin(|r|)) that holds the nearest-rank 95th percentile.
  int P95Bin() const;
  // The statistics, from the |r| of every residual added whose Bin is P95Bin().
  ResidualStats Finish(std::vector<double> abs_in_p95_bin, double radius_ut) const;

  static int Bin(double abs_value) {
    uint64_t bits;
    std::memcpy(&bits, &abs_value, sizeof(bits));
    return static_cast<int>(bits >> 49);  // Sign (0), exponent, top 3 bits of the fraction.
  }

 private:
  double shift_;
  double sum_ = 0.0;          // Σ (r − shift)
  double sum_squares_ = 0.0;  // Σ (r − shift)²
  double max_abs_ = 0.0;
  std::size_t count_ = 0;
  std::vector<uint32_t> histogram_;  // Enough: a table holds at most 2³² − 1 rows.
};

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_RESIDUAL_STATS_H_
