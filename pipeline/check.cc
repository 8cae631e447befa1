#include "pipeline/check.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string_view>

#include "common/parallel_for.h"
#include "common/utf8.h"
#include "io/samples_reader.h"
#include "solver/ellipsoid_fit.h"
#include "solver/imu_calibration.h"

namespace ironfit {
namespace {

// The sensor the user gave must be the calibration's: a file of another chain would be read
// with the wrong counts-to-µT factors and give plausible wrong numbers.
Status CheckSensor(const CheckRequest& request, const CalibrationFile& file) {
  if (!request.sensor) return Status::Ok();
  SensorChain given;
  Status status = SensorChainFor(*request.sensor, &given);
  if (!status.ok()) return status;
  const SensorChain& chain = file.chain;
  if (given.model() != chain.model() || (request.asa_given && given.asa() != chain.asa()) ||
      (request.ak8963_bits_given && given.ak8963_bits() != chain.ak8963_bits()) ||
      (request.scale_given && given.sensitivity_ut_per_lsb() != chain.sensitivity_ut_per_lsb())) {
    return Status::BadInput(PrintableUtf8(request.calibration) + " is a calibration for " +
                            chain.Describe() + ", not for the sensor the flags give (" +
                            given.Describe() +
                            "): apply it to samples of the sensor it was made for, or leave "
                            "the sensor flags out");
  }
  return Status::Ok();
}

// How to read the samples: the calibration's columns unless the request overrides them.
SamplesCsvOptions CsvOptions(const CheckRequest& request, const CalibrationFile& file) {
  SamplesCsvOptions csv;
  csv.columns = SplitList(request.columns.value_or(""));
  if (csv.columns.empty() && !file.input.columns[0].empty()) {
    csv.columns.assign(file.input.columns.begin(), file.input.columns.end());
  }
  csv.imu_column = request.imu_column.value_or(file.input.imu_column);
  csv.overflow_column = request.hofl_column.value_or(file.input.overflow_column);
  return CsvOptionsForSensor(file.chain, csv);
}

// apply repeats its input's rows with calibrated columns after them, which only CSV has, and
// check reads its input as apply does: a MotionCal stream or a ULog is refused by name rather
// than with the CSV reader's message about its header. `text` is what was read, which starts
// with the format's marks even when the CSV read stopped early.
Status RefuseOtherFormats(const std::string& command, const std::string& source,
                          const std::string& text, Status status) {
  const SamplesFormat format =
      DetectSamplesFormat(std::string_view(text).substr(0, kFormatProbeBytes));
  if (format == SamplesFormat::kCsv) return status;
  const bool apply = command == "apply";
  return Status::BadInput(
      PrintableUtf8(source) + " is " +
      (format == SamplesFormat::kUlog ? "a PX4 ULog" : "a MotionCal stream (Raw: lines)") + ": " +
      (apply ? "apply writes its input's rows back as CSV with the calibrated field added, and "
               "reads CSV only"
             : "check reads CSV only, as apply does") +
      "; write the samples as CSV (x,y,z columns) and " +
      (apply ? "apply the calibration to that" : "check the calibration on that"));
}

// The whole input (the output repeats its rows), from a file or standard input ("-").
Status ReadSamples(const std::string& command, const std::string& source,
                   const SamplesCsvOptions& csv, std::string* text, SampleTable* table) {
  std::ifstream file;
  if (source != "-") {
    file.open(source, std::ios::binary);
    if (!file) return Status::BadInput(source + ": cannot open: " + std::strerror(errno));
  }
  const Status status = source == "-" ? ReadSamplesCsv(std::cin, "stdin", csv, text, table)
                                      : ReadSamplesCsv(file, source, csv, text, table);
  return RefuseOtherFormats(command, source == "-" ? "stdin" : source, *text, status);
}

// The calibration entry for the samples of IMU `name`; a file of one IMU read without an IMU
// column takes that IMU's calibration.
Status FindCalibration(const CalibrationFile& file, const std::string& calibration_path,
                       const std::string& name, bool by_imu, std::size_t* entry) {
  const CalibrationFileImu* found = file.Find(name);
  if (found == nullptr && !by_imu && file.imus.size() == 1) found = &file.imus[0];
  if (found == nullptr) {
    std::string known;
    for (const CalibrationFileImu& imu : file.imus) known += (known.empty() ? "" : ", ") + imu.imu;
    return Status::BadInput("IMU '" + name + "' of the samples has no calibration in " +
                            PrintableUtf8(calibration_path) + " (it has IMU " + known + ")");
  }
  if (!found->error.empty()) {
    return Status::BadInput("IMU '" + name + "' was not calibrated in " +
                            PrintableUtf8(calibration_path) + ": " + found->error);
  }
  *entry = static_cast<std::size_t>(found - file.imus.data());
  return Status::Ok();
}

// This recording fitted on its own, as `fit` would with default settings, and the angle between
// where it and the calibration point over the sphere: what the calibration's directions get
// wrong on this recording, beyond what its own residuals show.
void AddDirectionSpread(const ImuSamples& samples, const CalibrationFileImu& calibration,
                        ImuCheck* check) {
  CalibrateOptions options;
  options.fit.residual_space = calibration.residual_space;
  options.warn_radius_outside_earth = false;  // Only the fit is used, not its warnings.
  SampleCounts counts;
  counts.read = samples.read;
  counts.saturated = samples.saturated;
  const ImuCalibration own = CalibrateImu(samples.name, samples.field_ut, counts, options);
  if (!own.fit_ok) {
    check->direction_spread_missing =
        "this recording cannot be fitted on its own: " + own.status.message();
    return;
  }
  check->direction_spread = CompareDirections(calibration.fit, own.fit.calibration);
}

// The calibration with its radius moved by the judged rows' mean residual: its MeasuredFieldUt
// is the field this recording measures through it.
Calibration AtJudgedRadius(const Calibration& fit, const ImuCheck& check) {
  Calibration moved = fit;
  moved.radius_ut += JudgedResiduals(check).mean_ut;
  return moved;
}

// The gates of `fit`, by its own ApplyQualityGates on what this recording shows under the
// calibration, after the share of flagged rows. The direction gate judges the fit's own
// covariance, which this recording does not have: it is judged on the calibration file's value
// (as fit judged it; not at all for a file without one, nor by apply), and the recording's
// own evidence is ImuCheck::direction_spread.
Verdict GatesVerdict(const ImuCheck& check, const CalibrationFileImu& calibration,
                     const CheckGates& gates, CheckScope scope) {
  Verdict verdict;
  if (gates.max_flagged_percent > 0.0) {
    const double v = check.flagged_percent;
    verdict.gates.push_back({"max_flagged_percent", v, gates.max_flagged_percent,
                             v <= gates.max_flagged_percent});  // Written so that NaN fails.
  }
  QualityGates quality = gates.quality;
  const bool judge_direction =
      scope != CheckScope::kApplyGates && calibration.direction_uncertainty_max_deg.has_value();
  if (!judge_direction) quality.max_direction_error_deg = 0.0;
  if (scope == CheckScope::kApplyGates) {  // Of fit's gates, the rms only.
    quality.min_coverage = quality.min_field_ut = quality.max_field_ut = 0.0;
    quality.max_offset_ut = 0.0;
  }
  ImuCalibration seen;
  seen.fit_ok = true;
  seen.fit_residuals = JudgedResiduals(check);
  seen.coverage = check.coverage;
  seen.fit.calibration = AtJudgedRadius(calibration.fit, check);
  if (judge_direction) {
    seen.fit.direction_uncertainty.max_deg = *calibration.direction_uncertainty_max_deg;
  }
  const Verdict fit_gates = ApplyQualityGates(seen, quality);
  verdict.gates.insert(verdict.gates.end(), fit_gates.gates.begin(), fit_gates.gates.end());
  for (const GateResult& gate : verdict.gates) verdict.pass = verdict.pass && gate.passed;
  return verdict;
}

}  // namespace

const ResidualStats& JudgedResiduals(const ImuCheck& check) {
  return check.kept.count > 0 ? check.kept : check.every;
}

Status CheckGates::Check() const {
  if (!(max_flagged_percent >= 0.0 && max_flagged_percent <= 100.0)) {
    return Status::BadInput("--max_flagged_percent is a percentage 0..100 (0 turns it off)");
  }
  return quality.Check();
}

Status ReadCalibrationAndSamples(const CheckRequest& request, CalibrationAndSamples* inputs) {
  Status status = ReadCalibrationFile(request.calibration, &inputs->file);
  if (status.ok()) status = CheckSensor(request, inputs->file);
  if (status.ok()) {
    status = ReadSamples(request.command, request.samples, CsvOptions(request, inputs->file),
                         &inputs->text, &inputs->table);
  }
  if (!status.ok()) return status;
  inputs->imus = SplitByImu(inputs->table, inputs->file.chain);
  inputs->calibration_of.assign(inputs->imus.size(), 0);
  for (std::size_t k = 0; k < inputs->imus.size(); ++k) {
    status = FindCalibration(inputs->file, request.calibration, inputs->imus[k].name,
                             !inputs->table.imu.empty(), &inputs->calibration_of[k]);
    if (!status.ok()) return status;
  }
  return Status::Ok();
}

ImuCheck JudgeImu(const ImuSamples& samples, const CalibrationFileImu& calibration,
                  const CheckGates& gates, CheckScope scope) {
  ImuCheck check;
  check.imu = samples.name;
  check.rows = samples.read;
  check.saturated = samples.saturated;
  check.radius_ut = calibration.fit.radius_ut;
  check.outliers =
      OutliersByRule(samples.field_ut, calibration.robust, calibration.residual_space,
                     calibration.outlier_threshold_ut, ParallelThreads(), &check.outlier);
  const std::size_t unsaturated = samples.field_ut.size();
  check.flagged_percent = unsaturated == 0 ? 0.0 : 100.0 * check.outliers / unsaturated;
  const Calibration& fit = calibration.fit;
  std::vector<double> kept_ut, every_ut;
  std::vector<Eigen::Vector3d> judged_calibrated_ut;
  kept_ut.reserve(unsaturated - check.outliers);
  judged_calibrated_ut.reserve(unsaturated);
  every_ut.reserve(unsaturated);
  for (std::size_t s = 0; s < unsaturated; ++s) {
    const Eigen::Vector3d calibrated_ut = fit.Apply(samples.field_ut[s]);
    const double residual_ut = calibrated_ut.norm() - fit.radius_ut;
    every_ut.push_back(residual_ut);
    // With every row flagged there is no rest: the gates judge every row (JudgedResiduals).
    if (check.outlier[s] && check.outliers < unsaturated) continue;
    if (!check.outlier[s]) kept_ut.push_back(residual_ut);
    judged_calibrated_ut.push_back(calibrated_ut);
  }
  check.kept = ComputeResidualStats(kept_ut, fit.radius_ut, ParallelThreads());
  check.every = ComputeResidualStats(every_ut, fit.radius_ut, ParallelThreads());
  check.coverage = ComputeCoverage(judged_calibrated_ut);
  check.measured_field_ut = MeasuredFieldUt(AtJudgedRadius(fit, check));
  check.offset_ut = fit.offset_ut.norm();
  if (scope == CheckScope::kEveryGate) AddDirectionSpread(samples, calibration, &check);
  check.verdict = GatesVerdict(check, calibration, gates, scope);
  return check;
}

Status CheckCalibrationFile(const CheckRequest& request, const CheckGates& gates,
                            CheckResult* result) {
  *result = CheckResult();
  CalibrationAndSamples inputs;
  Status status = ReadCalibrationAndSamples(request, &inputs);
  if (!status.ok()) return status;
  for (std::size_t k = 0; k < inputs.imus.size(); ++k) {
    const ImuSamples& imu = inputs.imus[k];
    if (imu.field_ut.empty()) {
      return Status::Undetermined("IMU '" + imu.name + "' of " + PrintableUtf8(request.samples) +
                                  " has no unsaturated rows to judge the calibration on");
    }
    result->imus.push_back(
        JudgeImu(imu, inputs.file.imus[inputs.calibration_of[k]], gates, CheckScope::kEveryGate));
    result->imus.back().outlier.clear();  // check writes no rows.
    result->pass = result->pass && result->imus.back().verdict.pass;
  }
  return Status::Ok();
}

}  // namespace ironfit
