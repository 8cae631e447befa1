// One calibration run, as `ironfit fit` does it for a file and `ironfit serve` for a request
// body: samples table -> one sample set per IMU -> calibration of each -> quality gates.
#ifndef IRONFIT_PIPELINE_CALIBRATION_RUN_H_
#define IRONFIT_PIPELINE_CALIBRATION_RUN_H_

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "io/calibration_json.h"
#include "io/samples_csv.h"
#include "pipeline/fit_parameters.h"
#include "pipeline/imu_samples.h"
#include "solver/imu_calibration.h"

namespace ironfit {

struct CalibrationRun {
  std::string source;      // The table's source name, for reports.
  CalibrationInput input;  // Where the samples came from, for the calibration file.
  std::vector<ImuSamples> imus;
  std::vector<ImuCalibration> results;  // One per IMU, in the same order.
  // The worst of the IMUs' outcomes (common/status.h): 0, 4 when a calibration fails a gate,
  // 3 when one could not be determined.
  int exit_status = 0;
};

// Called before each IMU is fitted (index, count), for a progress line.
using ImuProgress =
    std::function<void(const ImuSamples& imu, std::size_t index, std::size_t count)>;

// Calibrates every IMU of `table` (consumed) and applies the gates to each that was calibrated.
void CalibrateTable(SampleTable&& table, const FitSettings& settings, CalibrationRun* run,
                    const ImuProgress& progress = nullptr);

// "pass" when every IMU was calibrated and passes its gates, else "fail".
const char* RunVerdict(const CalibrationRun& run);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_CALIBRATION_RUN_H_
