// The calibration file of docs/calibration-format.md ("format": "ironfit.calibration/1").
#ifndef IRONFIT_IO_CALIBRATION_JSON_H_
#define IRONFIT_IO_CALIBRATION_JSON_H_

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/samples_csv.h"
#include "sensors/sensor_chain.h"
#include "solver/imu_calibration.h"
#include "solver/residual_stats.h"

namespace ironfit {

inline constexpr const char* kCalibrationFormat = "ironfit.calibration/1";

nlohmann::ordered_json ResidualStatsToJson(const ResidualStats& stats);

// Where the samples came from and which columns held them: what `ironfit apply` needs to
// read another file of the same logger the same way.
struct CalibrationInput {
  std::string source;
  std::array<std::string, 3> columns;  // Header names of the x, y, z columns.
  std::string imu_column;              // Empty: none.
  std::string overflow_column;         // Empty: none.
  // How the file was read (SampleTable's members of the same names): the reader, the µT per
  // value its format declares (0: none), the rows skipped under --bad_rows=skip (all counted,
  // the first kListedSkippedRows listed) and the lines that are not samples (MotionCal's).
  std::string format = "csv";
  double declared_ut_per_value = 0.0;
  int64_t skipped_row_count = 0;
  std::vector<SkippedRow> skipped_rows;
  int64_t other_lines = 0;
  // --spacing_ut (solver/sample_spacing.h): the spacing the samples were kept at (0: all kept)
  // and how many were left out for it.
  double spacing_ut = 0.0;
  int64_t spaced_out = 0;
};

// One entry of "imus" per IMU; one that could not be calibrated carries "error" and its
// sample counts instead of a calibration.
nlohmann::ordered_json CalibrationToJson(const SensorChain& chain,
                                         const std::vector<ImuCalibration>& imus,
                                         const CalibrationInput& input = {});

}  // namespace ironfit

#endif  // IRONFIT_IO_CALIBRATION_JSON_H_
