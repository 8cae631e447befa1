#include "solver/firmware_formula.h"

#include <cmath>

namespace ironfit {

FirmwareConstants MakeFirmwareConstants(FirmwareVariant variant, const Eigen::Vector3d& raw_min,
                                        const Eigen::Vector3d& raw_max,
                                        const std::array<int, 3>& asa, float sensitivity) {
  FirmwareConstants constants;
  constants.sensitivity = sensitivity;
  for (int i = 0; i < 3; ++i) {
    constants.scale[i] = static_cast<float>((raw_max[i] - raw_min[i]) / 2.0);
    if (variant == FirmwareVariant::kMpu9250) {
      constants.offset[i] = static_cast<float>((raw_max[i] + raw_min[i]) / 2.0);
      constants.factor[i] =
          ((float)asa[i] + 128) * 1.0f / 256;  // The legacy formula's own expression.
    } else {
      constants.offset[i] = 0.0f;
      constants.factor[i] = 1.0f;
    }
  }
  constants.avg = (constants.scale[0] + constants.scale[1] + constants.scale[2]) / 3;
  return constants;
}

std::array<float, 3> FirmwareFormulaUnrounded(const FirmwareConstants& c,
                                              const std::array<int16_t, 3>& raw) {
  std::array<float, 3> out;
  for (int i = 0; i < 3; ++i) {
    out[i] = (((float)raw[i] - c.offset[i]) / c.scale[i]) * c.sensitivity * c.factor[i] * c.avg;
  }
  return out;
}

std::array<int16_t, 3> ApplyFirmwareFormula(const FirmwareConstants& constants,
                                            const std::array<int16_t, 3>& raw) {
  const std::array<float, 3> value = FirmwareFormulaUnrounded(constants, raw);
  std::array<int16_t, 3> out;
  for (int i = 0; i < 3; ++i) {
    const float v = value[i];
    if (std::isnan(v)) {
      out[i] = 0;
    } else if (v >= 32767.0f) {
      out[i] = 32767;
    } else if (v <= -32768.0f) {
      out[i] = -32768;
    } else {
      out[i] = static_cast<int16_t>(v);  // Truncates toward zero, as the C cast does.
    }
  }
  return out;
}

}  // namespace ironfit
