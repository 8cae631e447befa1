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
  // A name no row has (hmc5883l is one now: tests/sensor_registry_test.cc).
  EXPECT_FALSE(ParseSensorModel("hmc5883", &model));
  EXPECT_FALSE(ParseSensorModel("", &model));
}

SensorOptions OptionsFor(SensorModel model, double range_gauss = 0.0) {
  SensorOptions options;
  options.model = model;
  options.range_gauss = range_gauss;
  return options;
}

// The message of a refused option set ("" when it was accepted: the test then fails).
std::string Refusal(const SensorOptions& options) {
  SensorChain chain;
  const Status status = SensorChain::Create(options, &chain);
  EXPECT_EQ(status.code(), Status::Code::kBadInput);
  return status.message();
}

TEST(SensorChainTest, RangeSelectsTheSensitivity) {
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(OptionsFor(SensorModel::kHmc5883l, 4.7), &chain).ok());
  // HMC5883L table 9: 390 LSB/gauss at ±4.7 gauss.
  EXPECT_DOUBLE_EQ(chain.ToMicrotesla(Eigen::Vector3d(390, 0, 0)).x(), 100.0);
  EXPECT_DOUBLE_EQ(chain.range_gauss(), 4.7);
  EXPECT_EQ(chain.Describe(), "hmc5883l, ±4.7 G, 0.25641 µT/LSB");
}

TEST(SensorChainTest, RefusesARangeTheChipDoesNotHave) {
  const std::string unknown = Refusal(OptionsFor(SensorModel::kHmc5883l, 3));
  EXPECT_NE(unknown.find("--sensor_range=3 is not a range of the hmc5883l"), std::string::npos)
      << unknown;
  EXPECT_NE(unknown.find("0.88, 1.3, 1.9, 2.5, 4, 4.7, 5.6, 8.1 gauss"), std::string::npos)
      << unknown;
  const std::string fixed = Refusal(OptionsFor(SensorModel::kAk8963, 49.12));
  EXPECT_NE(fixed.find("--sensor_range applies only to a chip with selectable ranges"),
            std::string::npos)
      << fixed;
  EXPECT_NE(fixed.find("the ak8963 has one full scale"), std::string::npos) << fixed;
  EXPECT_NE(Refusal(OptionsFor(SensorModel::kGeneric, 2)).find("--sensor_range applies only"),
            std::string::npos);
  EXPECT_NE(Refusal(OptionsFor(SensorModel::kLis3mdl, -4)).find("--sensor_range must be"),
            std::string::npos);
}

TEST(SensorChainTest, RefusesFlagsOfAnotherKindOfSensor) {
  SensorOptions scale = OptionsFor(SensorModel::kHmc5883l);
  scale.input_scale = 100;
  EXPECT_NE(Refusal(scale).find("--input_scale is for --sensor=generic"), std::string::npos);
  SensorOptions bits = OptionsFor(SensorModel::kAk09916);
  bits.ak8963_bits = 14;
  const std::string message = Refusal(bits);
  EXPECT_NE(message.find("--ak8963_bits applies only to --sensor=ak8963"), std::string::npos)
      << message;
  EXPECT_NE(message.find("ak09916"), std::string::npos) << message;
  SensorOptions asa = OptionsFor(SensorModel::kQmc5883l);
  asa.asa = {170, 128, 128};
  EXPECT_NE(Refusal(asa).find("--asa applies only to --sensor=ak8963 or ak8975"),
            std::string::npos);
}

TEST(SensorChainTest, Ak8975AppliesItsAsa) {
  SensorOptions options = OptionsFor(SensorModel::kAk8975);
  options.asa = {192, 128, 64};
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(options, &chain).ok());
  // AK8975 datasheet 8.3.11: Hadj = H × ((ASA − 128) × 0.5 / 128 + 1); 0.3 µT/LSB.
  const Eigen::Vector3d field = chain.ToMicrotesla(Eigen::Vector3d(1000, 1000, 1000));
  EXPECT_DOUBLE_EQ(field.x(), 1000 * ((192 - 128) * 0.5 / 128 + 1) * 0.3);
  EXPECT_DOUBLE_EQ(field.y(), 300.0);
  EXPECT_DOUBLE_EQ(field.z(), 1000 * ((64 - 128) * 0.5 / 128 + 1) * 0.3);
}

TEST(SensorChainTest, AnAliasIsDescribedAsItsChip) {
  SensorOptions options = OptionsFor(SensorModel::kAk8963);
  options.alias = "mpu9250";
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(options, &chain).ok());
  EXPECT_EQ(chain.Describe().rfind("ak8963 (the MPU-9250's magnetometer), 16-bit, 0.15 µT/LSB", 0),
            0u)
      << chain.Describe();
  // Named by the chip itself, the line is as before.
  EXPECT_EQ(MakeChain(SensorModel::kAk8963).Describe().rfind("ak8963, 16-bit, 0.15 µT/LSB", 0), 0u);
}

// Each chip's overflow shows as a saturated sample: the sentinel or the clipping level.
TEST(SensorChainTest, OverflowIsSaturationForEveryChip) {
  struct Case {
    SensorModel model;
    Eigen::Vector3d clipped;  // From the datasheet.
    Eigen::Vector3d inside;
  };
  const Case cases[] = {
      {SensorModel::kHmc5883l, {12, -4096, 40}, {2046, -2047, 0}},  // -4096: overflow.
      {SensorModel::kAk8975, {4095, 0, 0}, {4094, -4095, 0}},
      {SensorModel::kAk09916, {0, 0, -32752}, {32751, -32751, 0}},
      {SensorModel::kLis3mdl, {32767, 0, 0}, {32766, -32767, 0}},
      {SensorModel::kQmc5883l, {0, -32768, 0}, {32766, -32767, 0}},
      {SensorModel::kMmc5983ma, {0, 131072, 131072}, {1, 262142, 131072}},
      {SensorModel::kMmc5983ma16, {65535, 32768, 32768}, {1, 65534, 32768}},
      {SensorModel::kIst8310, {0, 5334, 0}, {5333, -5333, 0}},
      {SensorModel::kBmm150, {-32768, 0, 0}, {-32767, 32766, 0}},
      {SensorModel::kRm3100, {8388607, 0, 0}, {8388606, -8388607, 0}},
  };
  for (const Case& c : cases) {
    SensorChain chain;
    ASSERT_TRUE(SensorChain::Create(OptionsFor(c.model), &chain).ok());
    EXPECT_TRUE(chain.IsSaturated(c.clipped)) << chain.Describe();
    EXPECT_FALSE(chain.IsSaturated(c.inside)) << chain.Describe();
  }
}

// MMC5983MA datasheet 8.1: offset binary about 131072 (18-bit), 16384 counts per gauss.
TEST(SensorChainTest, Mmc5983maCountsAreConvertedAboutTheCentre) {
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(OptionsFor(SensorModel::kMmc5983ma), &chain).ok());
  const Eigen::Vector3d field =
      chain.ToMicrotesla(Eigen::Vector3d(131072, 131072 + 16384, 131072 - 8192));
  EXPECT_DOUBLE_EQ(field.x(), 0.0);
  EXPECT_DOUBLE_EQ(field.y(), 100.0);  // 1 gauss.
  EXPECT_DOUBLE_EQ(field.z(), -50.0);
  EXPECT_TRUE(chain.ToRaw(field).isApprox(Eigen::Vector3d(131072, 147456, 122880), 1e-15));
}

}  // namespace
}  // namespace ironfit
