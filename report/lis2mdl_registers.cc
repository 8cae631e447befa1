#include "report/lis2mdl_registers.h"

#include <algorithm>
#include <cmath>

namespace ironfit {
namespace {

int16_t RoundToInt16(double counts) {
  return static_cast<int16_t>(std::clamp(std::round(counts), -32768.0, 32767.0));
}

}  // namespace

Lis2mdlRegisters Lis2mdlOffsetRegisters(const ImuCalibration& imu, const SensorChain& chain) {
  Lis2mdlRegisters registers;
  if (imu.firmware.has_value()) {
    registers.minmax_centre = imu.firmware->offset_registers;
    registers.has_minmax = true;
  }
  const Eigen::Vector3d& offset_ut = imu.fit.calibration.offset_ut;
  // The registers hold output counts (1.5 mG = 0.15 µT per LSB, as the output): the fit's offset
  // through the chain's µT per count, the inverse of SensorChain::ToMicrotesla without a centre
  // (two's complement output).
  const Eigen::Vector3d ut_per_count = chain.adjustment() * chain.sensitivity_ut_per_lsb();
  if (imu.fit_ok && offset_ut.allFinite()) {
    for (int i = 0; i < 3; ++i) registers.counts[i] = RoundToInt16(offset_ut[i] / ut_per_count[i]);
    registers.from_fit = true;
  } else {
    registers.counts = registers.minmax_centre;
  }
  return registers;
}

}  // namespace ironfit
