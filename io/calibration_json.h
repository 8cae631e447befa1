// The calibration file of interface.md ("format": "ironfit.calibration/1").
#ifndef IRONFIT_IO_CALIBRATION_JSON_H_
#define IRONFIT_IO_CALIBRATION_JSON_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sensors/sensor_chain.h"
#include "solver/imu_calibration.h"
#include "solver/residual_stats.h"

namespace ironfit {

inline constexpr const char* kCalibrationFormat = "ironfit.calibration/1";

nlohmann::ordered_json ResidualStatsToJson(const ResidualStats& stats);

// One entry of "imus" per IMU; one that could not be calibrated carries "error" and its
// sample counts instead of a calibration.
nlohmann::ordered_json CalibrationToJson(const SensorChain& chain,
                                         const std::vector<ImuCalibration>& imus);

}  // namespace ironfit

#endif  // IRONFIT_IO_CALIBRATION_JSON_H_
