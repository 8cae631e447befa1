#include "pipeline/calibration_run.h"

#include <glog/logging.h>

#include <utility>

#include "solver/quality_gates.h"

namespace ironfit {

void CalibrateTable(SampleTable&& table, const FitSettings& settings, CalibrationRun* run,
                    const ImuProgress& progress) {
  run->source = table.source;
  run->input = {table.source, table.columns, settings.csv.imu_column, table.overflow_column};
  run->imus = SplitByImu(std::move(table), settings.chain);
  run->results.clear();
  run->exit_status = 0;
  for (std::size_t k = 0; k < run->imus.size(); ++k) {
    const ImuSamples& imu = run->imus[k];
    if (progress) progress(imu, k, run->imus.size());
    SampleCounts counts;
    counts.read = imu.read;
    counts.saturated = imu.saturated;
    run->results.push_back(CalibrateImu(imu.name, imu.field_ut, counts, settings.calibrate));
    ImuCalibration& result = run->results.back();
    run->exit_status = WorseExitStatus(run->exit_status, result.status.exit_status());
    if (result.fit_ok) {
      result.verdict = ApplyQualityGates(result, settings.gates);
      if (!result.verdict->pass) {
        run->exit_status = WorseExitStatus(run->exit_status, kGateFailedExitStatus);
      }
    }
    VLOG(1) << "IMU " << imu.name << " calibrated";
  }
}

const char* RunVerdict(const CalibrationRun& run) {
  for (const ImuCalibration& result : run.results) {
    if (!result.fit_ok || !result.verdict || !result.verdict->pass) return "fail";
  }
  return run.results.empty() ? "fail" : "pass";
}

}  // namespace ironfit
