#include "sensors/sensor_chain.h"

#include <gtest/gtest.h>

#include "tests/test_chain.h"

namespace ironfit {
namespace {

// The seed: ASA 140 -> (140 + 128) / 256.
TEST(SensorChainTest, SeedAsaExample) { EXPECT_DOUBLE_EQ(AsaAdjustment(140), 1.046875); }

// The seed: raw 32767 × 0.1465 µT/LSB ≈ 4799.85 µT, × 1.046875 ≈ 5024.7 µT: beyond the range,
// so saturated. The seed's 0.1465 is 4800/32768 rounded, and 4799.85 is what the unrounded
// value gives; × 1.046875 that is 5024.85 µT, which the seed rounds loosely to 5024.7. Either
// way it is past the datasheet's 4912 µT, and the count is at the output limit.
TEST(SensorChainTest, SeedSaturationExample) {
  const double seed_sensitivity = 4800.0 / 32768;
  EXPECT_NEAR(seed_sensitivity, 0.1465, 5e-5);
  const double unadjusted = 32767 * seed_sensitivity;
  EXPECT_NEAR(unadjusted, 4799.85, 0.005);
  const double adjusted = unadjusted * AsaAdjustment(140);
  EXPECT_NEAR(adjusted, 5024.85, 0.005);
  EXPECT_NEAR(adjusted, 5024.7, 0.15);
  EXPECT_GT(adjusted, 4912.0);

  SensorOptions options;
  options.model = SensorModel::kAk8963;
  options.asa = {140, 128, 128};
  options.sensitivity_ut_per_lsb = seed_sensitivity;  // As --sensitivity_ut would give it.
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(options, &chain).ok());
  const Eigen::Vector3d raw(32767, 0, 0);
  EXPECT_NEAR(chain.ToMicrotesla(raw).x(), adjusted, 1e-9);
  EXPECT_TRUE(chain.IsSaturated(raw));
}

// The seed: 71.25 LSB × 0.15 µT/LSB = 10.6875 µT.
TEST(SensorChainTest, SeedSensitivityExample) {
  const SensorChain chain = MakeChain(SensorModel::kAk8963);
  EXPECT_DOUBLE_EQ(chain.sensitivity_ut_per_lsb(), 0.15);
  EXPECT_DOUBLE_EQ(chain.ToMicrotesla(Eigen::Vector3d(71.25, 0, 0)).x(), 10.6875);
}

TEST(SensorChainTest, Ak8963AppliesAsaPerAxis) {
  const SensorChain chain = MakeChain(SensorModel::kAk8963, {176, 178, 165});
  const Eigen::Vector3d field = chain.ToMicrotesla(Eigen::Vector3d(100, -200, 300));
  EXPECT_DOUBLE_EQ(field.x(), 100 * (176 + 128) / 256.0 * 0.15);
  EXPECT_DOUBLE_EQ(field.y(), -200 * (178 + 128) / 256.0 * 0.15);
  EXPECT_DOUBLE_EQ(field.z(), 300 * (165 + 128) / 256.0 * 0.15);
  EXPECT_TRUE(chain.ToRaw(field).isApprox(Eigen::Vector3d(100, -200, 300), 1e-12));
}

// Datasheet: 16-bit output spans -32760..32760, 14-bit -8190..8190.
TEST(SensorChainTest, Ak8963SaturatesAtTheDatasheetLimits) {
  const SensorChain chain16 = MakeChain(SensorModel::kAk8963);
  EXPECT_FALSE(chain16.IsSaturated(Eigen::Vector3d(32759, -32759, 0)));
  EXPECT_TRUE(chain16.IsSaturated(Eigen::Vector3d(0, 32760, 0)));
  EXPECT_TRUE(chain16.IsSaturated(Eigen::Vector3d(0, 0, -32760)));
  EXPECT_TRUE(chain16.IsSaturated(Eigen::Vector3d(-32768, 0, 0)));

  const SensorChain chain14 = MakeChain(SensorModel::kAk8963, {128, 128, 128}, 14);
  EXPECT_DOUBLE_EQ(chain14.sensitivity_ut_per_lsb(), 0.6);
  EXPECT_FALSE(chain14.IsSaturated(Eigen::Vector3d(8189, -8189, 0)));
  EXPECT_TRUE(chain14.IsSaturated(Eigen::Vector3d(8190, 0, 0)));
  EXPECT_EQ(chain14.max_raw(), 8191);
}

TEST(SensorChainTest, Lis2mdlIsInt16AtPoint15) {
  const SensorChain chain = MakeChain(SensorModel::kLis2mdl);
  EXPECT_DOUBLE_EQ(chain.ToMicrotesla(Eigen::Vector3d(1000, 0, 0)).x(), 150.0);
  EXPECT_FALSE(chain.IsSaturated(Eigen::Vector3d(32766, -32767, 0)));
  EXPECT_TRUE(chain.IsSaturated(Eigen::Vector3d(32767, 0, 0)));
  EXPECT_TRUE(chain.IsSaturated(Eigen::Vector3d(0, -32768, 0)));
  EXPECT_EQ(chain.min_raw(), -32768);
  EXPECT_EQ(chain.max_raw(), 32767);
}

TEST(SensorChainTest, GenericScalesAndNeverSaturates) {
  SensorOptions options;
  options.input_scale = 100.0;  // gauss
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(options, &chain).ok());
  EXPECT_DOUBLE_EQ(chain.ToMicrotesla(Eigen::Vector3d(0.5, 0, 0)).x(), 50.0);
  EXPECT_FALSE(chain.IsSaturated(Eigen::Vector3d(1e30, 0, 0)));
  EXPECT_FALSE(chain.reads_counts());
}

TEST(SensorChainTest, SensitivityFlagOverridesDatasheet) {
  SensorOptions options;
  options.model = SensorModel::kAk8963;
  options.sensitivity_ut_per_lsb = 0.1495;  // The seed's firmware constant.
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(options, &chain).ok());
  EXPECT_DOUBLE_EQ(chain.ToMicrotesla(Eigen::Vector3d(1000, 0, 0)).x(), 149.5);
}

TEST(SensorChainTest, RejectsImpossibleOptions) {
  SensorChain chain;
  SensorOptions options;
  options.model = SensorModel::kAk8963;
  options.asa = {256, 128, 128};
  Status status = SensorChain::Create(options, &chain);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  EXPECT_NE(status.message().find("256"), std::string::npos);

  options.asa = {128, 128, -1};
  EXPECT_FALSE(SensorChain::Create(options, &chain).ok());

  options.asa = {128, 128, 128};
  options.ak8963_bits = 12;
  EXPECT_FALSE(SensorChain::Create(options, &chain).ok());

  SensorOptions lis;
  lis.model = SensorModel::kLis2mdl;
  lis.asa = {170, 128, 128};
  EXPECT_FALSE(SensorChain::Create(lis, &chain).ok());

  SensorOptions generic;
  generic.input_scale = 0.0;
  EXPECT_FALSE(SensorChain::Create(generic, &chain).ok());
}

TEST(SensorChainTest, ParsesModelNames) {
  SensorModel model;
  for (const char* name : {"generic", "ak8963", "lis2mdl"}) {
    ASSERT_TRUE(ParseSensorModel(name, &model));
    EXPECT_EQ(SensorModelName(model), name);
  }
  EXPECT_FALSE(ParseSensorModel("hmc5883l", &model));
}

}  // namespace
}  // namespace ironfit
