// `ironfit apply --calibration=CAL.json [--output=OUT.csv] SAMPLES.csv`: the calibration applied
// to every row of a samples file of the same sensor (pipeline/apply.h), with the verdict line;
// exit 4 when most rows are flagged or the rms gate fails (the rows are written all the same).
#include <gflags/gflags.h>

#include <iostream>

#include "common/outcome.h"
#include "pipeline/apply.h"
#include "tools/check_flags.h"
#include "tools/command_line.h"
#include "tools/commands.h"

DEFINE_string(calibration, "",
              "apply, check: the calibration file written by `ironfit fit --json`");
DECLARE_string(output);  // Shared with synth (synth_command.cc): the samples CSV it writes.

namespace ironfit {

int RunApplyCommand(const std::vector<std::string>& files) {
  Status status = CheckCommandArguments("apply", files);
  CheckGates gates;
  if (status.ok()) status = CheckGatesFromFlags(&gates);
  if (!status.ok()) return ReportFailure(status);
  ApplyRequest request;
  static_cast<CheckRequest&>(request) = CheckRequestFromFlags("apply", files[0]);
  request.output = FLAGS_output.empty() ? "-" : FLAGS_output;
  ApplySummary summary;
  status = ApplyCalibrationFile(request, gates, &summary);
  if (!status.ok()) return ReportFailure(status);
  // The summary goes where it does not mix with the CSV.
  (request.output == "-" ? std::cerr : std::cout) << FormatApplySummary(request, summary);
  return ExitStatus(summary.check.pass ? Outcome::kCalibrated : Outcome::kGateFailed);
}

}  // namespace ironfit
