// Gross values injected into a recording, and the acceptance of issue 12 item 2: the fit of the
// recording with a share of its rows replaced by gross values stays within 2 of the clean fit's
// standard errors (offset and soft iron) of the clean fit, and finds the outliers that the
// gross values are. Shared by tests/robust_start_test.cc and tests/robustness_report.cc.
//
// The truth of the outlier count: the clean fit's own outliers among the rows left untouched,
// plus the injected rows that are separable from the ellipsoid, i.e. those that the clean fit's
// rule (its robust calibration and threshold, OutliersByRule) makes outliers; for a stuck axis,
// every injected row (it is found by its repeated value, solver/stuck_axis.h, wherever it
// lies). An injected row that happens to lie on the ellipsoid (a zero row
// at the field's distance from the offset, a byte swap that leaves a value unchanged) is not
// an outlier, and a fit that keeps it is right to.
#ifndef IRONFIT_TESTS_GROSS_VALUES_H_
#define IRONFIT_TESTS_GROSS_VALUES_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "solver/imu_calibration.h"

namespace ironfit {

enum class GrossKind { kSentinel, kByteSwap, kZero, kStuck, kSpike };
inline constexpr GrossKind kGrossKinds[] = {GrossKind::kSentinel, GrossKind::kByteSwap,
                                            GrossKind::kZero, GrossKind::kStuck, GrossKind::kSpike};
const char* GrossKindName(GrossKind kind);

// A recording as the file gives it, and how its values become sensor counts and µT.
struct Recording {
  std::string name;
  std::vector<Eigen::Vector3d> values;  // As written in the file.
  double counts_per_value = 1.0;        // Sensor counts per file value.
  double ut_per_count = 1.0;            // µT per count.
  std::vector<Eigen::Vector3d> FieldUt() const;
};

// The x,y,z columns of a samples CSV (read by io/, generic sensor at unit scale); false with a
// message on stderr when it cannot be read.
bool LoadRecording(const std::string& path, const std::string& name, double counts_per_value,
                   double ut_per_count, Recording* recording);

// The standard synthetic case of tests/accuracy_report.cc (5,000 samples, 0.3 µT noise, 48 µT,
// axis ratios 1.1/1.0/0.92 rotated), as if an AK8963 (0.15 µT per count) had read it.
Recording SyntheticRecording(uint64_t seed);

// The recording in µT with round(fraction · N) rows, chosen at random, replaced by `kind`:
//  sentinel   one random axis reads −4096 counts (the HMC5883L's overflow value)
//  byte swap  one random axis' int16 count with its two bytes swapped (an I2C read misordered)
//  zero       all three axes read 0 (a failed read left as zeros)
//  stuck      one axis (the same for every row) keeps the value it had at the first such row
//  spike      the offset plus a random direction times 5–20 × the field
// `clean` is the recording's clean calibration (its offset and field, for the spikes).
struct Contaminated {
  std::vector<Eigen::Vector3d> field_ut;
  std::vector<uint8_t> injected;  // 1 where a row was replaced.
  std::size_t injected_count = 0;
};
Contaminated InjectGross(const Recording& recording, GrossKind kind, double fraction,
                         const ImuCalibration& clean, uint64_t seed);

struct RobustnessResult {
  bool fit_ok = false;
  std::string message;  // The contaminated fit's status when it failed.
  double max_z = 0.0;   // max |Δ| / σ over offset and soft iron (σ of the clean fit).
  std::size_t injected = 0;
  std::size_t separable = 0;  // Injected rows the clean fit's rule makes outliers.
  std::size_t truth = 0;      // separable + the clean fit's outliers among untouched rows.
  std::size_t found = 0;      // The contaminated fit's outlier count.
  bool pass = false;          // fit_ok, max_z ≤ 2 and |found − truth| ≤ 10 % of truth.
};

// The clean calibration of a recording: CalibrateImu with default options.
ImuCalibration CalibrateClean(const std::vector<Eigen::Vector3d>& field_ut);

RobustnessResult MeasureRobustness(const Recording& recording, const ImuCalibration& clean,
                                   GrossKind kind, double fraction, uint64_t seed);

}  // namespace ironfit

#endif  // IRONFIT_TESTS_GROSS_VALUES_H_
