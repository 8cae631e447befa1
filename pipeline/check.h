// `ironfit check`: a calibration file judged on another recording of the same sensor, and the
// verdict `ironfit apply` prints. Both read the calibration and the samples the same way
// (ReadCalibrationAndSamples) and judge each IMU's rows the same way (JudgeImu).
#ifndef IRONFIT_PIPELINE_CHECK_H_
#define IRONFIT_PIPELINE_CHECK_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "io/calibration_file.h"
#include "io/samples_csv.h"
#include "pipeline/fit_parameters.h"
#include "pipeline/imu_samples.h"
#include "solver/coverage.h"
#include "solver/quality_gates.h"
#include "solver/residual_stats.h"
#include "solver/sphere_directions.h"
#include "solver/verdict.h"

namespace ironfit {

struct CheckRequest {
  std::string command = "check";  // The command, for messages: "check" or "apply".
  std::string calibration;        // The calibration file (`ironfit fit --json`).
  std::string samples;            // The samples file; "-": standard input.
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

// The calibration file, the samples as read, and each IMU's samples with its calibration.
struct CalibrationAndSamples {
  CalibrationFile file;
  std::string text;  // The samples file's bytes as read (apply writes its rows back).
  SampleTable table;
  std::vector<ImuSamples> imus;
  std::vector<std::size_t> calibration_of;  // imus[k]'s entry in file.imus.
};

// Reads both inputs; every refusal (unreadable, not CSV, another sensor than the flags give,
// an IMU the calibration lacks or could not calibrate) is kBadInput naming the file.
Status ReadCalibrationAndSamples(const CheckRequest& request, CalibrationAndSamples* inputs);

// The gates of `fit` (QualityGates) and the one only a calibration applied to other rows
// needs: the share of rows its outlier rule flags.
struct CheckGates {
  QualityGates quality;
  // Many rows flagged: the calibration does not describe this recording, whatever the rms of
  // the rows left says (the case flagged 99 % and showed a good rms for the rest).
  // The limit comes from what the rule does on clean data. It flags a residual beyond 5 robust
  // standard deviations of the fit's own residuals (EllipsoidFit::outlier_sigmas): 5.7e-7 of
  // Gaussian noise. On real recordings it flags little more: fitted on the first half of each
  // of the six recordings of /work/shared/datasets/real and applied to the second half, 0 to
  // 0.34 % of the rows (14 of 4095, the HMC5883L; docs/cli.md, "check"); the fits themselves
  // flag 0 to 0.01 %. A calibration that flags more than 5 % of another recording of its sensor
  // sees residuals well beyond its own noise on one row in twenty: the recording is not the
  // one it describes (another board, a new magnet nearby, another chain). 5 % is also where
  // `fit` warns of many outliers in its own samples (AddFitWarnings), so both say the same.
  double max_flagged_percent = 5.0;

  Status Check() const;
};

// Which gates to apply: `check` all of them; `apply` only those that say the calibration does
// not fit the rows it was applied to (the flagged share and the rms), since a recording in use
// (a flight, a drive) need not cover the sphere.
enum class CheckScope { kEveryGate, kApplyGates };

struct ImuCheck {
  std::string imu;
  std::size_t rows = 0;          // Rows of this IMU, saturated ones included.
  std::size_t saturated = 0;     // Left out, as the fit leaves them out.
  std::size_t outliers = 0;      // Flagged by the calibration's outlier rule.
  double radius_ut = 0.0;        // The calibration's reference radius.
  double flagged_percent = 0.0;  // Of the unsaturated rows.
  ResidualStats kept;            // |B| − radius over the rows neither saturated nor flagged.
  ResidualStats every;           // Over every unsaturated row.
  Coverage100 coverage;          // Of the judged rows' calibrated directions.
  // The field the judged rows measure (det S = 1 scale). The judged rows are the kept ones, or
  // every unsaturated row when the rule flags them all (then there is no rest to judge).
  double measured_field_ut = 0.0;
  double offset_ut = 0.0;  // |offset| of the calibration.
  // How far the calibration's directions are from this recording's own fit, over the sphere
  // (CompareDirections); unset, with why, when this recording cannot be fitted on its own.
  // Shown, not gated: fit's direction gate judges the fit's own 1σ uncertainty (0.015–0.3° on
  // the real recordings), while the fits of the two halves of a real recording differ by
  // 1.1–1.5° at most over the sphere where the first half passes fit's gates (0.05° on
  // synthetic samples with 0.3 µT noise; docs/cli.md, "check"): real recordings are not
  // ellipsoids to that precision, and the same limit would fail every good calibration.
  std::optional<DirectionDifference> direction_spread;
  std::string direction_spread_missing;
  Verdict verdict;
  std::vector<uint8_t> outlier;  // Per sample of the IMU: 1 if flagged.
};

// The residuals the gates judge: of the kept rows, or of every unsaturated row when none is kept.
const ResidualStats& JudgedResiduals(const ImuCheck& check);

// Judges one IMU's samples under its calibration. With CheckScope::kApplyGates the rows are
// not refitted (the direction spread is left unset).
ImuCheck JudgeImu(const ImuSamples& samples, const CalibrationFileImu& calibration,
                  const CheckGates& gates, CheckScope scope);

struct CheckResult {
  std::vector<ImuCheck> imus;
  bool pass = true;
};

// `ironfit check`: reads both inputs and judges every IMU with every gate.
Status CheckCalibrationFile(const CheckRequest& request, const CheckGates& gates,
                            CheckResult* result);

// What `check` prints: the verdict line, then one aligned table per IMU (check_text.cc).
std::string FormatCheckReport(const CheckRequest& request, const CheckResult& result);

// The verdict line of a result (report/verdict.h), without a line end.
std::string CheckVerdictLine(const CheckResult& result);

}  // namespace ironfit

#endif  // IRONFIT_PIPELINE_CHECK_H_
