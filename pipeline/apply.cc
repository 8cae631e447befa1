#include "pipeline/apply.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <vector>

#include "common/atomic_file.h"
#include "common/parallel_for.h"
#include "common/utf8.h"
#include "io/applied_csv.h"
#include "io/calibration_file.h"
#include "io/samples_csv.h"
#include "io/samples_reader.h"
#include "pipeline/imu_samples.h"
#include "solver/ellipsoid_fit.h"

namespace ironfit {
namespace {

// The sensor the user gave must be the calibration's: a file of another chain would be read
// with the wrong counts-to-µT factors and give plausible wrong numbers.
Status CheckSensor(const ApplyRequest& request, const CalibrationFile& file) {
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
SamplesCsvOptions CsvOptions(const ApplyRequest& request, const CalibrationFile& file) {
  SamplesCsvOptions csv;
  csv.columns = SplitList(request.columns.value_or(""));
  if (csv.columns.empty() && !file.input.columns[0].empty()) {
    csv.columns.assign(file.input.columns.begin(), file.input.columns.end());
  }
  csv.imu_column = request.imu_column.value_or(file.input.imu_column);
  csv.overflow_column = request.hofl_column.value_or(file.input.overflow_column);
  return CsvOptionsForSensor(file.chain, csv);
}

// apply repeats its input's rows with calibrated columns after them, which only CSV has: a
// MotionCal stream or a ULog is refused by name rather than with the CSV reader's message about
// its header. `text` is what was read, which starts with the format's marks even when the CSV
// read stopped early.
Status RefuseOtherFormats(const std::string& source, const std::string& text, Status status) {
  const SamplesFormat format =
      DetectSamplesFormat(std::string_view(text).substr(0, kFormatProbeBytes));
  if (format == SamplesFormat::kCsv) return status;
  return Status::BadInput(
      PrintableUtf8(source) + " is " +
      (format == SamplesFormat::kUlog ? "a PX4 ULog" : "a MotionCal stream (Raw: lines)") +
      ": apply writes its input's rows back as CSV with the calibrated field added, and reads "
      "CSV only; write the samples as CSV (x,y,z columns) and apply the calibration to that");
}

// The whole input (the output repeats its rows), from a file or standard input ("-").
Status ReadSamples(const std::string& source, const SamplesCsvOptions& csv, std::string* text,
                   SampleTable* table) {
  std::ifstream file;
  if (source != "-") {
    file.open(source, std::ios::binary);
    if (!file) return Status::BadInput(source + ": cannot open: " + std::strerror(errno));
  }
  const Status status = source == "-" ? ReadSamplesCsv(std::cin, "stdin", csv, text, table)
                                      : ReadSamplesCsv(file, source, csv, text, table);
  return RefuseOtherFormats(source == "-" ? "stdin" : source, *text, status);
}

// The calibration entry for the samples of IMU `name`; a file of one IMU read without an IMU
// column takes that IMU's calibration.
Status FindCalibration(const CalibrationFile& file, const std::string& calibration_path,
                       const std::string& name, bool by_imu, const CalibrationFileImu** entry) {
  *entry = file.Find(name);
  if (*entry == nullptr && !by_imu && file.imus.size() == 1) *entry = &file.imus[0];
  if (*entry == nullptr) {
    std::string known;
    for (const CalibrationFileImu& imu : file.imus) known += (known.empty() ? "" : ", ") + imu.imu;
    return Status::BadInput("IMU '" + name + "' of the samples has no calibration in " +
                            PrintableUtf8(calibration_path) + " (it has IMU " + known + ")");
  }
  if (!(*entry)->error.empty()) {
    return Status::BadInput("IMU '" + name + "' was not calibrated in " +
                            PrintableUtf8(calibration_path) + ": " + (*entry)->error);
  }
  return Status::Ok();
}

// Every row first as saturated, calibrated by its IMU's calibration; then the samples that were
// kept overwrite their rows with their flag.
std::vector<AppliedRow> ApplyRows(const CalibrationFile& file, const SampleTable& table,
                                  const std::vector<ImuSamples>& imus,
                                  const std::vector<const CalibrationFileImu*>& calibration_of,
                                  ApplySummary* summary) {
  const bool by_imu = !table.imu.empty();
  std::vector<AppliedRow> rows(table.values.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const CalibrationFileImu& c = *calibration_of[by_imu ? table.imu[i] : 0];
    rows[i].calibrated_ut = c.fit.Apply(file.chain.ToMicrotesla(table.values[i]));
    rows[i].flag = AppliedFlag::kSaturated;
  }
  std::vector<double> residuals;  // Of the rows the calibration is good for.
  for (std::size_t k = 0; k < imus.size(); ++k) {
    const ImuSamples& imu = imus[k];
    const CalibrationFileImu& c = *calibration_of[k];
    std::vector<uint8_t> outlier;
    summary->outliers += OutliersByRule(imu.field_ut, c.robust, c.residual_space,
                                        c.outlier_threshold_ut, ParallelThreads(), &outlier);
    summary->saturated += imu.saturated;
    for (std::size_t s = 0; s < imu.field_ut.size(); ++s) {
      AppliedRow& row = rows[imu.RowOf(s)];
      row.calibrated_ut = c.fit.Apply(imu.field_ut[s]);
      row.flag = outlier[s] ? AppliedFlag::kOutlier : AppliedFlag::kNone;
      if (!outlier[s]) residuals.push_back(row.calibrated_ut.norm() - c.fit.radius_ut);
    }
  }
  summary->rows = rows.size();
  summary->stats = ComputeResidualStats(residuals, 1.0, ParallelThreads());
  return rows;
}

}  // namespace

Status ApplyCalibrationFile(const ApplyRequest& request, ApplySummary* summary) {
  *summary = ApplySummary();
  // Input files are never written: an output that names an input (by any path) is refused.
  if (SameFile(request.samples, request.output) || SameFile(request.calibration, request.output)) {
    return Status::BadInput("--output=" + PrintableUtf8(request.output) +
                            " names an input file; inputs are never written");
  }
  CalibrationFile file;
  Status status = ReadCalibrationFile(request.calibration, &file);
  if (status.ok()) status = CheckSensor(request, file);
  std::string text;
  SampleTable table;
  if (status.ok()) status = ReadSamples(request.samples, CsvOptions(request, file), &text, &table);
  if (!status.ok()) return status;

  const std::vector<ImuSamples> imus = SplitByImu(table, file.chain);
  std::vector<const CalibrationFileImu*> calibration_of(imus.size());
  for (std::size_t k = 0; k < imus.size(); ++k) {
    status = FindCalibration(file, request.calibration, imus[k].name, !table.imu.empty(),
                             &calibration_of[k]);
    if (!status.ok()) return status;
  }
  const std::vector<AppliedRow> rows = ApplyRows(file, table, imus, calibration_of, summary);
  return WriteFileAtomically(request.output, FormatAppliedCsv(text, table, rows));
}

std::string FormatApplySummary(const ApplyRequest& request, const ApplySummary& summary) {
  char line[256];
  std::snprintf(line, sizeof(line),
                "applied %s to %zu rows of %s (%zu saturated, %zu outliers); |B| - radius over "
                "the rest: rms %.3f µT, max %.3f µT\n",
                PrintableUtf8(request.calibration).c_str(), summary.rows,
                PrintableUtf8(request.samples).c_str(), summary.saturated, summary.outliers,
                summary.stats.rms_ut, summary.stats.max_abs_ut);
  return line;
}

}  // namespace ironfit
