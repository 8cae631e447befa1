// One calibration run, as `ironfit fit` does it for a file and `ironfit serve` for a request
// body: samples table -> one sample set per IMU -> calibration of each -> quality gates.
#ifndef IRONFIT_PIPELINE_CALIBRATION_RUN_H_
#define IRONFIT_PIPELINE_CALIBRATION_RUN_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "io/calibration_json.h"
#include "io/samples_csv.h"
#include "pipeline/fit_parameters.h"
#include "pipeline/imu_samples.h"
#include "solver/imu_calibration.h"

namespace ironfit {

struct CalibrationRun {
  std::string source;      // The table's source name, for reports.
  CalibrationInput input;  // Where the samples came from and how they were read.
  // The chain the samples were read with: FitSettings::chain, or the unit the file declares
  // (pipeline/declared_units.h). Every output describes this one.
  SensorChain chain;
  std::vector<ImuSamples> imus;
  std::vector<ImuCalibration> results;  // One per IMU, in the same order.
  // Per IMU: the device id the input gave it (SampleTable::imu_device_ids), −1 for none; empty
  // when the format has none.
  std::vector<int64_t> device_ids;
  // The worst of the IMUs' outcomes (common/outcome.h): kGateFailed when a calibration fails a
  // gate, kUndetermined when one could not be determined.
  Outcome outcome = Outcome::kCalibrated;
};

// Called before each IMU is fitted (index, count), for a progress line.
using ImuProgress =
    std::function<void(const ImuSamples& imu, std::size_t index, std::size_t count)>;

// Calibrates every IMU of `table` (consumed) and applies the gates to each that was calibrated;
// adds to each IMU's warnings what the user most likely meant (pipeline/input_hints.h). BadInput
// when the sensor flags contradict the unit the file declares; a calibration that could not be
// made is in run->outcome.
Status CalibrateTable(SampleTable&& table, const FitSettings& settings, CalibrationRun* run,
                      const ImuProgress& progress = nullptr);

// What a long step of a run is doing, for a progress line ("reading FILE", "fitting IMU 0 (1 of
// 2, 5000 samples)"); called with "" when the step is over.
using RunProgress = std::function<void(const std::string& doing)>;

// The per-file run of `ironfit fit`: reads `file` ("-": standard input) and calibrates it as
// CalibrateTable does. A file that cannot be read is the Status; a calibration that could not
// be made is in run->outcome.
Status ReadAndCalibrateFile(const std::string& file, const FitSettings& settings,
                            const RunProgress& progress, CalibrationRun* run);

// Seconds since `start`, for the logs and metrics of a run's stages.
double SecondsSince(std::chrono::steady_clock::time_point start);

// "pass" when every IMU was calibrated and passes its gates, else "fail".
const char* RunVerdict(const CalibrationRun& run);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_CALIBRATION_RUN_H_
