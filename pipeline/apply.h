// `ironfit apply`: a calibration file applied to every row of a samples file of the same sensor
// (io/applied_csv.h says what is written), for the command line.
#ifndef IRONFIT_PIPELINE_APPLY_H_
#define IRONFIT_PIPELINE_APPLY_H_

#include <cstddef>
#include <optional>
#include <string>

#include "common/status.h"
#include "pipeline/fit_parameters.h"
#include "solver/residual_stats.h"

namespace ironfit {

struct ApplyRequest {
  std::string calibration;  // The calibration file (`ironfit fit --json`).
  std::string samples;      // The samples file; "-": standard input.
  std::string output;       // The CSV to write; "-": standard output.
  // The sensor, when the user described it: it must be the calibration's. Only the members
  // given are compared (the model always).
  std::optional<FitParameters> sensor;
  bool asa_given = false;
  bool ak8963_bits_given = false;
  bool scale_given = false;  // --sensitivity_ut or --input_scale.
  // Columns that override the calibration file's; unset: as the calibration was made from.
  std::optional<std::string> columns;
  std::optional<std::string> imu_column;
  std::optional<std::string> hofl_column;
};

struct ApplySummary {
  std::size_t rows = 0;
  std::size_t saturated = 0;
  std::size_t outliers = 0;
  ResidualStats stats;  // |B| − radius over the rows neither saturated nor outliers.
};

// Reads both inputs, applies each IMU's calibration to its rows and writes request.output
// whole or not at all; inputs are never written. Every refusal is kBadInput.
Status ApplyCalibrationFile(const ApplyRequest& request, ApplySummary* summary);

// "applied CAL to N rows of SAMPLES (S saturated, O outliers); |B| - radius over the rest: ...".
std::string FormatApplySummary(const ApplyRequest& request, const ApplySummary& summary);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_APPLY_H_
