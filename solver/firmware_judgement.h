// The legacy firmware formula (firmware_formula.h) evaluated on the samples as a third method
// beside min/max and the fit, with what it gets wrong and the order that corrects it.
//
// The formula multiplies by the ASA factor *after* each axis was normalised by its own raw
// half-range, so axis i comes out with radius sensitivity·factor[i]·avg: the sphere is
// re-distorted by the spread of the three factors (a few % with ASA values like 176, 178,
// 165). The corrected order takes the factor inside the normalisation: in µT the half-range is
// factor[i]·scale[i]·sensitivity, and the formula becomes
//
//   out[i] = (int16)( ((float)raw[i] − offset[k][i]) / scale[k][i] · sensitivity · avg_adjusted[k]
//   ) avg_adjusted[k] = (factor[k][0]·scale[k][0] + factor[k][1]·scale[k][1]
//                      + factor[k][2]·scale[k][2]) / 3
//
// which is min/max on the µT values (minmax.h), cast to whole µT. LIS2MDL's factor is 1, so it
// has no such error; its formula takes offset 0 because the chip subtracts the hard-iron
// offset written into its offset registers, and it is judged on the counts as the chip would
// deliver them with the registers written (raw − register value).
#ifndef IRONFIT_SOLVER_FIRMWARE_JUDGEMENT_H_
#define IRONFIT_SOLVER_FIRMWARE_JUDGEMENT_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "solver/calibration.h"
#include "solver/firmware_formula.h"
#include "solver/minmax.h"
#include "solver/residual_stats.h"
#include "solver/sphere_directions.h"

namespace ironfit {

// How the firmware's counts relate to ironfit's µT samples.
struct FirmwareOptions {
  FirmwareVariant variant = FirmwareVariant::kMpu9250;
  std::array<int, 3> asa = {128, 128, 128};  // kMpu9250 only.
  float sensitivity = 0.15f;                 // µT/LSB, as the formula's `sensitivity`.
  // µT per raw count of each axis in ironfit's sensor chain (ASA factor · sensitivity), to
  // recover the counts from the samples.
  Eigen::Vector3d ut_per_count = Eigen::Vector3d::Constant(0.15);
};

struct FirmwareJudgement {
  FirmwareVariant variant = FirmwareVariant::kMpu9250;
  FirmwareConstants constants;  // Under the legacy names, as the firmware holds them.
  // Raw-count extremes of the unsaturated samples (the min/max the constants come from).
  Eigen::Vector3d raw_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d raw_max = Eigen::Vector3d::Zero();
  // LIS2MDL: the hard-iron offset in counts for OFFSET_X/Y/Z_REG (0x45–0x4A), which the chip
  // subtracts from each reading; the min/max centre, rounded. Zero for MPU9250.
  std::array<int16_t, 3> offset_registers = {0, 0, 0};

  // The sphere the formula aims at: sensitivity·avg·mean(factor) µT; and each axis' radius
  // after the formula, sensitivity·factor[i]·avg, whose spread is the re-distortion.
  double radius_ut = 0.0;
  Eigen::Vector3d axis_radius_ut = Eigen::Vector3d::Zero();
  // The formula exactly (float arithmetic, int16 cast) on the samples the fit used, or on all
  // when there is no fit; and the largest and rms direction difference from the fit (0 without
  // one), without the cast.
  ResidualStats residuals;
  DirectionDifference vs_fit;
  Calibration as_calibration;  // The formula without the cast, in ironfit's convention.

  // The corrected order (header comment): its one average, residuals and direction difference.
  float avg_adjusted = 1.0f;
  ResidualStats corrected_residuals;
  DirectionDifference corrected_vs_fit;
};

// Whether the three ASA factors differ, and so the legacy formula's order of operations matters
// (the corrected order is then worth showing).
inline bool AsaFactorsDiffer(const FirmwareJudgement& f) {
  return f.constants.factor[0] != f.constants.factor[1] ||
         f.constants.factor[1] != f.constants.factor[2];
}

// Judges the formula on samples_ut (unsaturated, in µT; not empty), whose min/max is minmax,
// on up to `threads` threads; excluded (when not empty) flags the fit's outliers, and fit is
// null when there is no fit.
FirmwareJudgement JudgeFirmwareFormula(const FirmwareOptions& options,
                                       const std::vector<Eigen::Vector3d>& samples_ut,
                                       const MinMaxCalibration& minmax,
                                       const std::vector<uint8_t>& excluded, const Calibration* fit,
                                       int threads = 1);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_FIRMWARE_JUDGEMENT_H_
