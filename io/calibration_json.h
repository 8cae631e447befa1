// The calibration file of docs/calibration-format.md ("format": "ironfit.calibration/1").
#ifndef IRONFIT_IO_CALIBRATION_JSON_H_
#define IRONFIT_IO_CALIBRATION_JSON_H_

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sensors/sensor_chain.h"
#include "solver/imu_calibration.h"
#include "solver/residual_stats.h"

namespace ironfit {

inline constexpr const char* kCalibrationFormat = "ironfit.calibration/1";

nlohmann::ordered_json ResidualStatsToJson(const ResidualStats& stats);

// Where the samples came from and which columns held them: what `ironfit apply` needs to
// read another file of the same logger the same way.
struct CalibrationInput {
  std::string source;
  std::array<std::string, 3> columns;  // Header names of the x, y, z columns.
  std::string imu_column;              // Empty: none.
  std::string overflow_column;         // Empty: none.
};

// One entry of "imus" per IMU; one that could not be calibrated carries "error" and its
// sample counts instead of a calibration.
nlohmann::ordered_json CalibrationToJson(const SensorChain& chain,
                                         const std::vector<ImuCalibration>& imus,
                                         const CalibrationInput& input = {});

}  // namespace ironfit

#endif  // IRONFIT_IO_CALIBRATION_JSON_H_
