// Why a failed rms gate failed: the causes that the residuals point to, each with its evidence,
// so that the report says what to do next rather than only that the calibration is poor.
//
// From the fit's residuals r_i = |S·(m_i − b)| − R in file order (the samples the fit used):
// - the sensor's own noise: white noise survives differencing, a slow disturbance does not, so
//   the second differences r_{i+1} − 2 r_i + r_{i−1}, of variance 6σ² for white noise σ, give
//   the white part of the residual; when it is most of the residual variance, the gate asks for
//   less than the sensor's noise (unless the residuals alternate in sign, lag-1 below −2/√N:
//   then they are not white);
// - a nearby magnet or current: residuals correlated in time, a lag-1 autocorrelation above
//   2/√N, white noise's 95 % bound for N samples (Box, Jenkins: the standard error of a white
//   series' autocorrelation is 1/√N);
// - the wrong sensor chain and two sensors mixed come from the input hints (pipeline), as
//   sentences given to RmsGateCauses.
#ifndef IRONFIT_SOLVER_RMS_CAUSES_H_
#define IRONFIT_SOLVER_RMS_CAUSES_H_

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "solver/imu_calibration.h"

namespace ironfit {

struct ResidualSeries {
  std::size_t samples = 0;      // Residuals in the series.
  double rms_ut = 0.0;          // About zero.
  double white_noise_ut = 0.0;  // From second differences: rms / √6.
  double lag1 = 0.0;            // Lag-1 autocorrelation (about the mean).
  // The same of each residual less the mean of its direction's cell (the 100 cells of
  // coverage.h): what the orientation does not explain. A misfit follows the direction, and a
  // device turned slowly visits directions in order, so the plain lag-1 of a real recording is
  // high whatever the cause; a field that changed with time stays correlated after this.
  double lag1_within_cells = 0.0;
  double white_lag1_limit = 0.0;  // 2/√N.
};

// The residual series of a fit (fit_ok) over `samples_ut`, the samples CalibrateImu was given,
// in file order, the fit's outliers left out. Empty (samples 0) with fewer than 3 residuals.
ResidualSeries FitResidualSeries(const ImuCalibration& result,
                                 const std::vector<Eigen::Vector3d>& samples_ut);

// Whether the verdict holds a failed max_rms_percent gate.
bool RmsGateFailed(const ImuCalibration& result);

// One sentence per likely cause, "max_rms_percent fails, likely cause, <cause>: <evidence>";
// chain_evidence and mixed_evidence are the input hints on the radius and on two interleaved
// sensors, empty when they say nothing. When nothing points anywhere, one sentence saying so.
std::vector<std::string> RmsGateCauses(const ResidualSeries& series,
                                       const std::string& chain_evidence,
                                       const std::string& mixed_evidence);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_RMS_CAUSES_H_
