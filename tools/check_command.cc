// `ironfit check --calibration=CAL.json SAMPLES.csv`: a calibration judged on another recording
// of the same sensor (pipeline/check.h); exit 0 when it holds, 4 when a gate fails.
#include <gflags/gflags.h>

#include <iostream>

#include "common/outcome.h"
#include "pipeline/check.h"
#include "tools/check_flags.h"
#include "tools/command_line.h"
#include "tools/commands.h"
#include "tools/sensor_flags.h"

DEFINE_double(max_flagged_percent, ironfit::CheckGates().max_flagged_percent,
              "check, apply: the largest share of rows (%) the calibration's outlier rule may "
              "flag (0: off)");

namespace ironfit {
namespace {

std::optional<std::string> GivenFlag(const char* name, const std::string& value) {
  return FlagGiven(name) ? std::optional<std::string>(value) : std::nullopt;
}

}  // namespace

CheckRequest CheckRequestFromFlags(const char* command, const std::string& samples) {
  CheckRequest request;
  request.command = command;
  request.calibration = FLAGS_calibration;
  request.samples = samples;
  if (SensorFlagsGiven()) request.sensor = FitParametersFromFlags();
  request.asa_given = FlagGiven("asa");
  request.ak8963_bits_given = FlagGiven("ak8963_bits");
  request.scale_given = FlagGiven("sensitivity_ut") || FlagGiven("input_scale");
  if (!FLAGS_columns.empty()) request.columns = FLAGS_columns;
  request.imu_column = GivenFlag("imu_column", FLAGS_imu_column);
  request.hofl_column = GivenFlag("hofl_column", FLAGS_hofl_column);
  return request;
}

Status CheckGatesFromFlags(CheckGates* gates) {
  const Status status = GatesFromFlags(&gates->quality);
  if (!status.ok()) return status;
  gates->max_flagged_percent = FLAGS_max_flagged_percent;
  return gates->Check();
}

Status CheckCommandArguments(const char* command, const std::vector<std::string>& files) {
  const std::string name = command;
  if (files.size() != 1) {
    return Status::BadInput(files.empty() ? name + " needs a samples file (or - for stdin)"
                                          : name + " takes one samples file");
  }
  if (FLAGS_calibration.empty()) {
    return Status::BadInput(name + " needs --calibration=CAL.json");
  }
  return Status::Ok();
}

int RunCheckCommand(const std::vector<std::string>& files) {
  Status status = CheckCommandArguments("check", files);
  CheckGates gates;
  if (status.ok()) status = CheckGatesFromFlags(&gates);
  CheckResult result;
  const CheckRequest request = CheckRequestFromFlags("check", files.empty() ? "" : files[0]);
  if (status.ok()) status = CheckCalibrationFile(request, gates, &result);
  if (!status.ok()) return ReportFailure(status);
  std::cout << FormatCheckReport(request, result);
  return ExitStatus(result.pass ? Outcome::kCalibrated : Outcome::kGateFailed);
}

}  // namespace ironfit
