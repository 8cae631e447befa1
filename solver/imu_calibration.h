// Everything ironfit works out for one IMU's samples: the methods' calibrations, their residual
// statistics, and the warnings a user should read before trusting them.
#ifndef IRONFIT_SOLVER_IMU_CALIBRATION_H_
#define IRONFIT_SOLVER_IMU_CALIBRATION_H_

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "common/status.h"
#include "solver/minmax.h"
#include "solver/residual_stats.h"

namespace ironfit {

struct SampleCounts {
  std::size_t read = 0;       // Rows of this IMU in the file.
  std::size_t used = 0;       // Entering the calibration.
  std::size_t saturated = 0;  // At the output limit or flagged by the sensor; left out.
  std::size_t outliers = 0;   // Rejected by the robust fit.
};

struct CalibrateOptions {
  // Local field magnitude, µT; 0 when unknown.
  double field_ut = 0.0;
  // Fewer usable samples than this cannot determine even min/max.
  std::size_t min_samples = 6;
};

struct ImuCalibration {
  std::string imu;
  // Not ok when this IMU could not be calibrated; the fields below are then unset.
  Status status;
  SampleCounts samples;
  MinMaxCalibration minmax;
  // Against the min/max reference sphere (radius = average): the raw samples with only the
  // offset removed, and the min/max calibrated samples.
  ResidualStats raw_residuals;
  ResidualStats minmax_residuals;
  std::vector<std::string> warnings;
};

// samples_ut are the unsaturated samples, in file order; counts.read and counts.saturated
// describe the rows they came from.
ImuCalibration CalibrateImu(const std::string& imu, const std::vector<Eigen::Vector3d>& samples_ut,
                            const SampleCounts& counts, const CalibrateOptions& options);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_IMU_CALIBRATION_H_
