// The LIS2MDL's hard-iron offset registers (OFFSET_X_REG_L .. OFFSET_Z_REG_H, 0x45..0x4A), which
// the chip subtracts from every reading (ST LIS2MDL datasheet DS12144, register description):
// the values ironfit tells firmware to write, shared by the C header and the reports so that
// they always show the same numbers.
#ifndef IRONFIT_REPORT_LIS2MDL_REGISTERS_H_
#define IRONFIT_REPORT_LIS2MDL_REGISTERS_H_

#include <array>
#include <cstdint>

#include "sensors/sensor_chain.h"
#include "solver/imu_calibration.h"

namespace ironfit {

struct Lis2mdlRegisters {
  // What to write: the fit's hard-iron offset in output counts, rounded (and clamped to int16);
  // the min/max centre when the IMU has no full fit; zero without either.
  std::array<int16_t, 3> counts = {0, 0, 0};
  bool from_fit = false;
  // The min/max centre of the raw counts, rounded, for comparison (zero without min/max). The
  // legacy formula's judgement (solver/firmware_judgement.h) was made with it in the registers.
  std::array<int16_t, 3> minmax_centre = {0, 0, 0};
  bool has_minmax = false;
};

// Meaningful for a LIS2MDL chain; for another chip it computes the same numbers, which no chip
// register takes.
Lis2mdlRegisters Lis2mdlOffsetRegisters(const ImuCalibration& imu, const SensorChain& chain);

}  // namespace ironfit

#endif  // IRONFIT_REPORT_LIS2MDL_REGISTERS_H_
