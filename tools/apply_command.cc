// `ironfit apply --calibration=CAL.json [--output=OUT.csv] SAMPLES.csv`: the calibration applied
// to every row of a samples file of the same sensor (pipeline/apply.h).
#include <gflags/gflags.h>

#include <iostream>

#include "common/outcome.h"
#include "pipeline/apply.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/sensor_flags.h"

DEFINE_string(calibration, "", "apply: the calibration file written by `ironfit fit --json`");
DECLARE_string(output);  // Shared with synth (synth_command.cc): the samples CSV it writes.

namespace ironfit {
namespace {

std::optional<std::string> GivenFlag(const char* name, const std::string& value) {
  return FlagGiven(name) ? std::optional<std::string>(value) : std::nullopt;
}

}  // namespace

int RunApplyCommand(const std::vector<std::string>& files) {
  if (files.size() != 1) {
    return ReportFailure(Status::BadInput(files.empty()
                                              ? "apply needs a samples file (or - for stdin)"
                                              : "apply takes one samples file"));
  }
  if (FLAGS_calibration.empty()) {
    return ReportFailure(Status::BadInput("apply needs --calibration=CAL.json"));
  }
  ApplyRequest request;
  request.calibration = FLAGS_calibration;
  request.samples = files[0];
  request.output = FLAGS_output.empty() ? "-" : FLAGS_output;
  if (SensorFlagsGiven()) request.sensor = FitParametersFromFlags();
  request.asa_given = FlagGiven("asa");
  request.ak8963_bits_given = FlagGiven("ak8963_bits");
  request.scale_given = FlagGiven("sensitivity_ut") || FlagGiven("input_scale");
  if (!FLAGS_columns.empty()) request.columns = FLAGS_columns;
  request.imu_column = GivenFlag("imu_column", FLAGS_imu_column);
  request.hofl_column = GivenFlag("hofl_column", FLAGS_hofl_column);
  ApplySummary summary;
  const Status status = ApplyCalibrationFile(request, &summary);
  if (!status.ok()) return ReportFailure(status);
  // The summary goes where it does not mix with the CSV.
  (request.output == "-" ? std::cerr : std::cout) << FormatApplySummary(request, summary);
  return ExitStatus(Outcome::kCalibrated);
}

}  // namespace ironfit
