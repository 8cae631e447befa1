#include "tools/apply_command.h"

#include <gflags/gflags.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "common/atomic_file.h"
#include "io/applied_csv.h"
#include "io/calibration_file.h"
#include "io/samples_csv.h"
#include "pipeline/imu_samples.h"
#include "solver/ellipsoid_fit.h"
#include "solver/residual_stats.h"
#include "tools/command_line.h"
#include "tools/sensor_flags.h"

DEFINE_string(calibration, "", "apply: the calibration file written by `ironfit fit --json`");
DECLARE_string(output);  // Shared with synth (synth_command.cc).

namespace ironfit {
namespace {

constexpr int kThreads = 2;

bool FlagGiven(const char* name) { return !gflags::GetCommandLineFlagInfoOrDie(name).is_default; }

// The sensor flags, when given, must describe the calibration's sensor: a file of another
// chain would be read with the wrong counts-to-µT factors and give plausible wrong numbers.
Status CheckSensorFlags(const CalibrationFile& file, const std::string& source) {
  if (!FlagGiven("sensor") && !FlagGiven("asa") && !FlagGiven("ak8963_bits") &&
      !FlagGiven("sensitivity_ut") && !FlagGiven("input_scale")) {
    return Status::Ok();
  }
  SensorChain flags_chain;
  Status status = SensorFromFlags(&flags_chain);
  if (!status.ok()) return status;
  const SensorChain& chain = file.chain;
  if (flags_chain.model() != chain.model() ||
      (FlagGiven("asa") && flags_chain.asa() != chain.asa()) ||
      (FlagGiven("ak8963_bits") && flags_chain.ak8963_bits() != chain.ak8963_bits()) ||
      ((FlagGiven("sensitivity_ut") || FlagGiven("input_scale")) &&
       flags_chain.sensitivity_ut_per_lsb() != chain.sensitivity_ut_per_lsb())) {
    return Status::BadInput(source + " is a calibration for " + chain.Describe() +
                            ", not for the sensor the flags give (" + flags_chain.Describe() +
                            "): apply it to samples of the sensor it was made for, or leave "
                            "the sensor flags out");
  }
  return Status::Ok();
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
                            calibration_path + " (it has IMU " + known + ")");
  }
  if (!(*entry)->error.empty()) {
    return Status::BadInput("IMU '" + name + "' was not calibrated in " + calibration_path + ": " +
                            (*entry)->error);
  }
  return Status::Ok();
}

}  // namespace

const char* ApplyUsage() {
  return "  --calibration=PATH   the calibration file of `ironfit fit --json` (required)\n"
         "  --output=PATH        the CSV to write (default: stdout)\n"
         "  --columns, --imu_column, --hofl_column   as for fit (default: as in the calibration)\n";
}

int RunApplyCommand(const std::vector<std::string>& files) {
  if (files.size() != 1) {
    return ReportFailure(Status::BadInput(files.empty()
                                              ? "apply needs a samples file (or - for stdin)"
                                              : "apply takes one samples file"));
  }
  if (FLAGS_calibration.empty()) {
    return ReportFailure(Status::BadInput("apply needs --calibration=CAL.json"));
  }
  const std::string& source = files[0];
  const std::string output = FLAGS_output.empty() ? "-" : FLAGS_output;
  // Input files are never written: an output that names an input (by any path) is refused.
  if (SameFile(source, output) || SameFile(FLAGS_calibration, output)) {
    return ReportFailure(
        Status::BadInput("--output=" + output + " names an input file; inputs are never written"));
  }
  CalibrationFile file;
  Status status = ReadCalibrationFile(FLAGS_calibration, &file);
  if (!status.ok()) return ReportFailure(status);
  status = CheckSensorFlags(file, FLAGS_calibration);
  if (!status.ok()) return ReportFailure(status);

  SamplesCsvOptions csv;
  csv.columns = SplitList(FLAGS_columns);
  if (csv.columns.empty() && !file.input.columns[0].empty()) {
    csv.columns.assign(file.input.columns.begin(), file.input.columns.end());
  }
  csv.imu_column = FlagGiven("imu_column") ? FLAGS_imu_column : file.input.imu_column;
  csv.overflow_column = FlagGiven("hofl_column") ? FLAGS_hofl_column : file.input.overflow_column;
  csv = CsvOptionsForSensor(file.chain, csv);
  // The whole input (the output repeats its rows), from a file or standard input ("-").
  std::string text;
  SampleTable table;
  if (source == "-") {
    status = ReadSamplesCsv(std::cin, "stdin", csv, &text, &table);
  } else {
    std::ifstream in(source, std::ios::binary);
    status = in ? ReadSamplesCsv(in, source, csv, &text, &table)
                : Status::BadInput(source + ": cannot open: " + std::strerror(errno));
  }
  if (!status.ok()) return ReportFailure(status);

  const bool by_imu = !table.imu.empty();
  const std::vector<ImuSamples> imus = SplitByImu(table, file.chain);
  // Every row first as saturated, calibrated by its IMU's calibration; then the samples that
  // were kept overwrite their rows.
  std::vector<const CalibrationFileImu*> calibration_of(imus.size());
  for (std::size_t k = 0; k < imus.size(); ++k) {
    status = FindCalibration(file, FLAGS_calibration, imus[k].name, by_imu, &calibration_of[k]);
    if (!status.ok()) return ReportFailure(status);
  }
  std::vector<AppliedRow> rows(table.values.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const CalibrationFileImu& c = *calibration_of[by_imu ? table.imu[i] : 0];
    rows[i].calibrated_ut = c.fit.Apply(file.chain.ToMicrotesla(table.values[i]));
    rows[i].flag = AppliedFlag::kSaturated;
  }
  std::size_t outliers = 0;
  std::vector<double> residuals;  // Of the rows the calibration is good for.
  for (std::size_t k = 0; k < imus.size(); ++k) {
    const ImuSamples& imu = imus[k];
    const CalibrationFileImu& c = *calibration_of[k];
    std::vector<uint8_t> outlier;
    outliers += OutliersByRule(imu.field_ut, c.robust, c.residual_space, c.outlier_threshold_ut,
                               kThreads, &outlier);
    for (std::size_t s = 0; s < imu.field_ut.size(); ++s) {
      AppliedRow& row = rows[imu.RowOf(s)];
      row.calibrated_ut = c.fit.Apply(imu.field_ut[s]);
      row.flag = outlier[s] ? AppliedFlag::kOutlier : AppliedFlag::kNone;
      if (!outlier[s]) residuals.push_back(row.calibrated_ut.norm() - c.fit.radius_ut);
    }
  }
  status = WriteFileAtomically(output, FormatAppliedCsv(text, table, rows));
  if (!status.ok()) return ReportFailure(status);

  std::size_t saturated = 0;
  for (const ImuSamples& imu : imus) saturated += imu.saturated;
  // The summary goes where it does not mix with the CSV.
  std::ostream& summary = output == "-" ? std::cerr : std::cout;
  const ResidualStats stats = ComputeResidualStats(residuals, 1.0, kThreads);
  char line[256];
  std::snprintf(line, sizeof(line),
                "applied %s to %zu rows of %s (%zu saturated, %zu outliers); |B| - radius over "
                "the rest: rms %.3f µT, max %.3f µT\n",
                FLAGS_calibration.c_str(), rows.size(), source.c_str(), saturated, outliers,
                stats.rms_ut, stats.max_abs_ut);
  summary << line;
  return 0;
}

}  // namespace ironfit
