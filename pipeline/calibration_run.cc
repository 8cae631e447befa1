#include "pipeline/calibration_run.h"

#include <glog/logging.h>

#include <utility>

#include "io/samples_reader.h"
#include "solver/quality_gates.h"

namespace ironfit {

void CalibrateTable(SampleTable&& table, const FitSettings& settings, CalibrationRun* run,
                    const ImuProgress& progress) {
  run->source = table.source;
  run->input = {table.source, table.columns, settings.csv.imu_column, table.overflow_column};
  run->imus = SplitByImu(std::move(table), settings.chain);
  run->results.clear();
  run->outcome = Outcome::kCalibrated;
  for (std::size_t k = 0; k < run->imus.size(); ++k) {
    const ImuSamples& imu = run->imus[k];
    if (progress) progress(imu, k, run->imus.size());
    SampleCounts counts;
    counts.read = imu.read;
    counts.saturated = imu.saturated;
    run->results.push_back(CalibrateImu(imu.name, imu.field_ut, counts, settings.calibrate));
    ImuCalibration& result = run->results.back();
    if (result.fit_ok) result.verdict = ApplyQualityGates(result, settings.gates);
    run->outcome = Worse(run->outcome, ImuOutcome(result));
    VLOG(1) << "IMU " << imu.name << " calibrated";
  }
}

Status ReadAndCalibrateFile(const std::string& file, const FitSettings& settings,
                            const RunProgress& progress, CalibrationRun* run) {
  const auto show = [&](const std::string& doing) {
    if (progress) progress(doing);
  };
  const auto start = std::chrono::steady_clock::now();
  show("reading " + file);
  SampleTable table;
  const Status status = ReadSamplesFile(file, settings.csv, &table);
  show("");
  if (!status.ok()) return status;
  LOG(INFO) << "read " << table.values.size() << " samples from " << table.source << " in "
            << SecondsSince(start) << " s";
  CalibrateTable(std::move(table), settings, run,
                 [&](const ImuSamples& imu, std::size_t index, std::size_t count) {
                   show("fitting IMU " + imu.name + " (" + std::to_string(index + 1) + " of " +
                        std::to_string(count) + ", " + std::to_string(imu.field_ut.size()) +
                        " samples)");
                 });
  show("");
  LOG(INFO) << "calibrated " << run->results.size() << " IMU(s) in " << SecondsSince(start) << " s";
  return Status::Ok();
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const char* RunVerdict(const CalibrationRun& run) {
  for (const ImuCalibration& result : run.results) {
    if (!result.fit_ok || !result.verdict || !result.verdict->pass) return "fail";
  }
  return run.results.empty() ? "fail" : "pass";
}

}  // namespace ironfit
