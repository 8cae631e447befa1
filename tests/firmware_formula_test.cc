#include "solver/firmware_formula.h"

#include <gtest/gtest.h>

namespace ironfit {
namespace {

const Eigen::Vector3d kRawMin(-200, -150, -420);
const Eigen::Vector3d kRawMax(300, 250, 100);

TEST(FirmwareFormulaTest, Mpu9250ConstantsFollowTheSeed) {
  const FirmwareConstants c =
      MakeFirmwareConstants(FirmwareVariant::kMpu9250, kRawMin, kRawMax, {176, 178, 165}, 0.1495f);
  EXPECT_FLOAT_EQ(c.offset[0], 50.0f);    // (300 + -200) / 2
  EXPECT_FLOAT_EQ(c.offset[2], -160.0f);  // (100 + -420) / 2
  EXPECT_FLOAT_EQ(c.scale[0], 250.0f);    // (300 − -200) / 2
  EXPECT_FLOAT_EQ(c.scale[1], 200.0f);
  EXPECT_FLOAT_EQ(c.scale[2], 260.0f);
  EXPECT_FLOAT_EQ(c.avg, (250.0f + 200.0f + 260.0f) / 3);
  EXPECT_FLOAT_EQ(c.factor[0], (176 + 128) / 256.0f);
  EXPECT_FLOAT_EQ(c.factor[2], (165 + 128) / 256.0f);
  EXPECT_FLOAT_EQ(c.sensitivity, 0.1495f);
}

TEST(FirmwareFormulaTest, Lis2mdlHasNoOffsetAndNoFactor) {
  const FirmwareConstants c =
      MakeFirmwareConstants(FirmwareVariant::kLis2mdl, kRawMin, kRawMax, {176, 178, 165}, 0.15f);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c.offset[i], 0.0f);
    EXPECT_EQ(c.factor[i], 1.0f);
  }
  EXPECT_FLOAT_EQ(c.scale[1], 200.0f);
}

// (int16)((((float)raw − offset) / scale) · sensitivity · factor · avg), term by term.
TEST(FirmwareFormulaTest, AppliesInTheFirmwareOrder) {
  const FirmwareConstants c =
      MakeFirmwareConstants(FirmwareVariant::kMpu9250, kRawMin, kRawMax, {176, 178, 165}, 0.1495f);
  const std::array<int16_t, 3> raw = {280, -140, 90};
  const std::array<float, 3> unrounded = FirmwareFormulaUnrounded(c, raw);
  for (int i = 0; i < 3; ++i) {
    const float expected =
        (((float)raw[i] - c.offset[i]) / c.scale[i]) * c.sensitivity * c.factor[i] * c.avg;
    EXPECT_EQ(unrounded[i], expected);
  }
  // x: (280 − 50) / 250 · 0.1495 · 1.1875 · 236.67 ≈ 38.65 µT, truncated to 38.
  EXPECT_NEAR(unrounded[0], 230.0 / 250.0 * 0.1495 * 1.1875 * (710.0 / 3), 1e-3);
  const std::array<int16_t, 3> out = ApplyFirmwareFormula(c, raw);
  EXPECT_EQ(out[0], 38);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i], static_cast<int16_t>(unrounded[i]));
}

TEST(FirmwareFormulaTest, CastTruncatesTowardZeroAndClamps) {
  FirmwareConstants c;  // offset 0, scale 1, factor 1, avg 1.
  c.sensitivity = 1.0f;
  const std::array<int16_t, 3> negative = ApplyFirmwareFormula(c, {-7, 7, 0});
  EXPECT_EQ(negative[0], -7);
  c.sensitivity = 0.99f;
  const std::array<int16_t, 3> truncated = ApplyFirmwareFormula(c, {-7, 7, 0});
  EXPECT_EQ(truncated[0], -6);  // -6.93 → -6, not -7.
  EXPECT_EQ(truncated[1], 6);
  c.sensitivity = 10.0f;
  const std::array<int16_t, 3> clamped = ApplyFirmwareFormula(c, {32000, -32000, 0});
  EXPECT_EQ(clamped[0], 32767);
  EXPECT_EQ(clamped[1], -32768);
}

}  // namespace
}  // namespace ironfit
