// The report `ironfit fit` prints for people: per IMU, the samples, the min/max parameters and
// the residual statistics side by side, and the warnings.
#ifndef IRONFIT_REPORT_TEXT_REPORT_H_
#define IRONFIT_REPORT_TEXT_REPORT_H_

#include <string>
#include <vector>

#include "io/calibration_json.h"
#include "sensors/sensor_chain.h"
#include "solver/imu_calibration.h"

namespace ironfit {

// input: how the samples were read, for the lines after the verdict (report_model.h).
std::string FormatTextReport(const std::string& source, const SensorChain& chain,
                             const std::vector<ImuCalibration>& imus,
                             const CalibrationInput& input = {});

}  // namespace ironfit

#endif  // IRONFIT_REPORT_TEXT_REPORT_H_
