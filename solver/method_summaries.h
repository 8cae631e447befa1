// Residual statistics and coverage of the three ways to read the samples that ironfit reports
// side by side — the raw cloud, min/max and the fit — in one pass over the samples.
#ifndef IRONFIT_SOLVER_METHOD_SUMMARIES_H_
#define IRONFIT_SOLVER_METHOD_SUMMARIES_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "solver/calibration.h"
#include "solver/coverage.h"
#include "solver/residual_stats.h"

namespace ironfit {

struct MethodSummaries {
  ResidualStats raw;  // |m − b| − R: min/max's offset and radius without its scales.
  ResidualStats minmax;
  Coverage100 minmax_coverage;
  ResidualStats fit;  // Only when a fit was given.
  Coverage100 fit_coverage;
};

// The summaries over the samples not flagged in excluded (when given and not empty), on up to
// `threads` threads, without a copy of the calibrated samples.
MethodSummaries SummarizeMethods(const std::vector<Eigen::Vector3d>& samples_ut,
                                 const Calibration& minmax, const Calibration* fit,
                                 const std::vector<uint8_t>* excluded, int threads);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_METHOD_SUMMARIES_H_
