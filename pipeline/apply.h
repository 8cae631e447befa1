// `ironfit apply`: a calibration file applied to every row of a samples file of the same sensor
// (io/applied_csv.h says what is written), for the command line, with the verdict of the gates
// that say whether the calibration fits those rows (pipeline/check.h, CheckScope::kApplyGates).
#ifndef IRONFIT_PIPELINE_APPLY_H_
#define IRONFIT_PIPELINE_APPLY_H_

#include <cstddef>
#include <string>

#include "common/status.h"
#include "pipeline/check.h"
#include "solver/residual_stats.h"

namespace ironfit {

// The inputs as `check` reads them (CheckRequest), and the CSV to write.
struct ApplyRequest : CheckRequest {
  ApplyRequest() { command = "apply"; }
  std::string output;  // "-": standard output.
};

struct ApplySummary {
  std::size_t rows = 0;
  std::size_t saturated = 0;
  std::size_t outliers = 0;
  ResidualStats stats;  // |B| − radius over the rows neither saturated nor outliers.
  CheckResult check;    // Per IMU: the flagged share and the rms, and their verdict.
};

// Reads both inputs, applies each IMU's calibration to its rows and writes request.output
// whole or not at all; inputs are never written. Every refusal is kBadInput. A verdict that
// fails is not an error: the rows are written, and summary->check.pass says it.
Status ApplyCalibrationFile(const ApplyRequest& request, const CheckGates& gates,
                            ApplySummary* summary);

// The verdict line (report/verdict.h), then "applied CAL to N rows of SAMPLES (S saturated,
// O outliers); |B| - radius over the rest: ...".
std::string FormatApplySummary(const ApplyRequest& request, const ApplySummary& summary);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_APPLY_H_
