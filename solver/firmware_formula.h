// The legacy firmware formula (docs/method.md), as the firmware applies it today on MPU9250
// (AK8963) and LIS2MDL, per IMU k and axis i:
//
//   out[i] = (int16)( ((float)raw[i] − offset[k][i]) / scale[k][i]
//                      · sensitivity · factor[k][i] · avg[k] )
//
//   scale[k][i]  = (max[i] − min[i]) / 2             over the raw counts
//   avg[k]       = (scale[k][0] + scale[k][1] + scale[k][2]) / 3
//   offset[k][i] = (max[i] + min[i]) / 2   MPU9250;   0 LIS2MDL (the chip's offset registers)
//   factor[k][i] = (ASA[i] + 128) / 256    MPU9250;   1 LIS2MDL
//
// Note the order: the ASA factor multiplies *after* each axis was normalised by its own raw
// range, so the spread of the three factors re-distorts the sphere (a later issue judges it).
// The result is whole µT, truncated toward zero by the cast.
#ifndef IRONFIT_SOLVER_FIRMWARE_FORMULA_H_
#define IRONFIT_SOLVER_FIRMWARE_FORMULA_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace ironfit {

enum class FirmwareVariant { kMpu9250, kLis2mdl };

// The constants under the firmware's own names, in float as the firmware holds them.
struct FirmwareConstants {
  std::array<float, 3> offset = {0, 0, 0};
  std::array<float, 3> scale = {1, 1, 1};
  std::array<float, 3> factor = {1, 1, 1};
  float avg = 1;
  float sensitivity = 0.15f;  // µT/LSB; the legacy firmware uses 0.1495.
};

// Constants from the raw-count extremes of one IMU's unsaturated samples. asa is ignored for
// kLis2mdl.
FirmwareConstants MakeFirmwareConstants(FirmwareVariant variant, const Eigen::Vector3d& raw_min,
                                        const Eigen::Vector3d& raw_max,
                                        const std::array<int, 3>& asa, float sensitivity);

// The formula before the int16 cast, in the firmware's float arithmetic (µT).
std::array<float, 3> FirmwareFormulaUnrounded(const FirmwareConstants& constants,
                                              const std::array<int16_t, 3>& raw);

// The formula exactly as the firmware computes it, cast included. C leaves a float outside
// int16 undefined when cast; here it clamps to the int16 limits instead.
std::array<int16_t, 3> ApplyFirmwareFormula(const FirmwareConstants& constants,
                                            const std::array<int16_t, 3>& raw);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_FIRMWARE_FORMULA_H_
