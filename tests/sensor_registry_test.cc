// Every row of the sensor registry against its datasheet. Each expected number is typed here
// from the datasheet named beside it, not taken from the table, so a typo in a row fails.
#include "sensors/sensor_registry.h"

#include <gtest/gtest.h>

#include <set>

#include "sensors/sensor_chain.h"

namespace ironfit {
namespace {

constexpr double kUtPerGauss = 100.0;  // 1 G = 100 µT (SI definition).

// The chain --sensor=name --sensor_range=range_gauss gives; the test fails if it is refused.
SensorChain Chain(const std::string& name, double range_gauss = 0.0, int ak8963_bits = 16) {
  SensorOptions options;
  EXPECT_TRUE(ParseSensorModel(name, &options.model)) << name;
  options.range_gauss = range_gauss;
  options.ak8963_bits = ak8963_bits;
  SensorChain chain;
  const Status status = SensorChain::Create(options, &chain);
  EXPECT_TRUE(status.ok()) << name << " " << range_gauss << ": " << status.message();
  return chain;
}

// The register limits and clipping levels of one setting.
void ExpectLimits(const SensorChain& chain, double min_raw, double max_raw, double low,
                  double high) {
  EXPECT_EQ(chain.min_raw(), min_raw) << chain.Describe();
  EXPECT_EQ(chain.max_raw(), max_raw) << chain.Describe();
  EXPECT_EQ(chain.saturation_low(), low) << chain.Describe();
  EXPECT_EQ(chain.saturation_high(), high) << chain.Describe();
}

TEST(SensorRegistryTest, EveryModelHasOneRowAndEveryNameIsUnique) {
  std::set<SensorModel> models;
  std::set<std::string> names;
  for (const SensorSpec& spec : SensorTable()) {
    EXPECT_TRUE(models.insert(spec.model).second) << spec.name;
    EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
    for (const SensorAlias& alias : spec.aliases) {
      EXPECT_TRUE(names.insert(alias.name).second) << alias.name;
    }
    EXPECT_EQ(&SensorSpecFor(spec.model), &spec) << spec.name;
    EXPECT_NE(std::string(spec.source), "") << spec.name;
    if (spec.model != SensorModel::kGeneric) {
      ASSERT_FALSE(spec.ranges.empty()) << spec.name;
      EXPECT_LT(spec.default_range, spec.ranges.size()) << spec.name;
    }
  }
  // The last enumerator: every value from kGeneric to it has a row.
  EXPECT_EQ(models.size(), static_cast<std::size_t>(SensorModel::kRm3100Cc300) + 1);
}

// AK8963 datasheet 8.3.5 (16-bit 0.15 µT/LSB, -32760..32760; 14-bit 0.6, -8190..8190), 8.3.6
// (ST2 HOFL), 8.3.11 (ASA). MPU-9250 product specification 1: its magnetometer is the AK8963.
TEST(SensorRegistryTest, Ak8963) {
  const SensorChain bits16 = Chain("ak8963");
  EXPECT_DOUBLE_EQ(bits16.sensitivity_ut_per_lsb(), 0.15);
  ExpectLimits(bits16, -32768, 32767, -32760, 32760);
  const SensorChain bits14 = Chain("ak8963", 0, 14);
  EXPECT_DOUBLE_EQ(bits14.sensitivity_ut_per_lsb(), 0.6);
  ExpectLimits(bits14, -8192, 8191, -8190, 8190);
  const SensorSpec& spec = SensorSpecFor(SensorModel::kAk8963);
  EXPECT_TRUE(spec.has_asa);
  EXPECT_EQ(spec.overflow_column, OverflowColumn::kHofl);
  SensorModel model;
  ASSERT_TRUE(ParseSensorModel("mpu9250", &model));
  EXPECT_EQ(model, SensorModel::kAk8963);
}

// AK8975 datasheet 8.3.4: 13-bit -4096..4095 at 0.3 µT/LSB; 8.3.11 ASA. MPU-9150's magnetometer.
TEST(SensorRegistryTest, Ak8975) {
  const SensorChain chain = Chain("mpu9150");
  EXPECT_EQ(chain.model(), SensorModel::kAk8975);
  EXPECT_DOUBLE_EQ(chain.sensitivity_ut_per_lsb(), 0.3);
  ExpectLimits(chain, -4096, 4095, -4096, 4095);
  EXPECT_TRUE(chain.spec().has_asa);
  EXPECT_EQ(chain.spec().overflow_column, OverflowColumn::kHofl);
}

// AK09916 datasheet 9.4.3: -32752..32752 at 0.15 µT/LSB, ST2 HOFL. ICM-20948's magnetometer.
TEST(SensorRegistryTest, Ak09916) {
  const SensorChain chain = Chain("icm20948");
  EXPECT_EQ(chain.model(), SensorModel::kAk09916);
  EXPECT_DOUBLE_EQ(chain.sensitivity_ut_per_lsb(), 0.15);
  ExpectLimits(chain, -32768, 32767, -32752, 32752);
  EXPECT_FALSE(chain.spec().has_asa);
  EXPECT_EQ(chain.spec().overflow_column, OverflowColumn::kHofl);
}

// LIS2MDL datasheet table 2: 1.5 mgauss/LSB, ±49.152 gauss. LSM303AGR table 3: the same.
TEST(SensorRegistryTest, Lis2mdl) {
  const SensorChain chain = Chain("lsm303agr");
  EXPECT_EQ(chain.model(), SensorModel::kLis2mdl);
  EXPECT_DOUBLE_EQ(chain.sensitivity_ut_per_lsb(), 1.5e-3 * kUtPerGauss);
  EXPECT_DOUBLE_EQ(chain.range_gauss(), 49.152);
  ExpectLimits(chain, -32768, 32767, -32768, 32767);
}

// LIS3MDL datasheet table 2: ±4/8/12/16 gauss at 6842/3421/2281/1711 LSB/gauss; 7.2: ±4 at reset.
TEST(SensorRegistryTest, Lis3mdl) {
  EXPECT_DOUBLE_EQ(Chain("lis3mdl").range_gauss(), 4);
  const std::pair<double, double> ranges[] = {{4, 6842}, {8, 3421}, {12, 2281}, {16, 1711}};
  for (const auto& [gauss, lsb_per_gauss] : ranges) {
    const SensorChain chain = Chain("lis3mdl", gauss);
    EXPECT_DOUBLE_EQ(chain.sensitivity_ut_per_lsb(), kUtPerGauss / lsb_per_gauss) << gauss;
    ExpectLimits(chain, -32768, 32767, -32768, 32767);
  }
}

// LSM9DS1 datasheet table 3: 0.14/0.29/0.43/0.58 mgauss/LSB at ±4/8/12/16 gauss; ±4 at reset.
TEST(SensorRegistryTest, Lsm9ds1) {
  EXPECT_DOUBLE_EQ(Chain("lsm9ds1").range_gauss(), 4);
  const std::pair<double, double> ranges[] = {{4, 0.14}, {8, 0.29}, {12, 0.43}, {16, 0.58}};
  for (const auto& [gauss, mgauss_per_lsb] : ranges) {
    EXPECT_NEAR(Chain("lsm9ds1", gauss).sensitivity_ut_per_lsb(), mgauss_per_lsb * 1e-3 * 100,
                1e-15)
        << gauss;
  }
}

// HMC5883L datasheet table 9: gains 1370..230 LSB/gauss at 0.88..8.1 gauss, 1090 (1.3 gauss)
// the default, output -2048..2047; data output registers: -4096 on overflow.
TEST(SensorRegistryTest, Hmc5883l) {
  EXPECT_DOUBLE_EQ(Chain("hmc5883l").range_gauss(), 1.3);
  const std::pair<double, double> gains[] = {{0.88, 1370}, {1.3, 1090}, {1.9, 820}, {2.5, 660},
                                             {4.0, 440},   {4.7, 390},  {5.6, 330}, {8.1, 230}};
  for (const auto& [gauss, lsb_per_gauss] : gains) {
    const SensorChain chain = Chain("hmc5883l", gauss);
    EXPECT_DOUBLE_EQ(chain.sensitivity_ut_per_lsb(), kUtPerGauss / lsb_per_gauss) << gauss;
    ExpectLimits(chain, -4096, 2047, -2048, 2047);
  }
  EXPECT_EQ(SensorSpecFor(SensorModel::kHmc5883l).overflow_value, -4096);
}

// QMC5883L datasheet table 2: ±2 gauss 12000 LSB/gauss, ±8 gauss 3000; 09H resets to ±2;
// status 06H bit 1 OVL.
TEST(SensorRegistryTest, Qmc5883l) {
  EXPECT_DOUBLE_EQ(Chain("qmc5883l").range_gauss(), 2);
  EXPECT_DOUBLE_EQ(Chain("qmc5883l", 2).sensitivity_ut_per_lsb(), kUtPerGauss / 12000);
  EXPECT_DOUBLE_EQ(Chain("qmc5883l", 8).sensitivity_ut_per_lsb(), kUtPerGauss / 3000);
  EXPECT_EQ(SensorSpecFor(SensorModel::kQmc5883l).overflow_column, OverflowColumn::kOvl);
}

// MMC5983MA datasheet table 2, 8.1: ±8 gauss; 18-bit 0..262143, null field 131072, 16384
// counts/gauss; 16-bit 0..65535, null 32768, 4096 counts/gauss.
TEST(SensorRegistryTest, Mmc5983ma) {
  const SensorChain bits18 = Chain("mmc5983ma");
  EXPECT_DOUBLE_EQ(bits18.sensitivity_ut_per_lsb(), kUtPerGauss / 16384);
  EXPECT_EQ(bits18.centre_counts(), 131072);
  EXPECT_DOUBLE_EQ(bits18.range_gauss(), 8);
  ExpectLimits(bits18, 0, 262143, 0, 262143);
  const SensorChain bits16 = Chain("mmc5983ma_16bit");
  EXPECT_DOUBLE_EQ(bits16.sensitivity_ut_per_lsb(), kUtPerGauss / 4096);
  EXPECT_EQ(bits16.centre_counts(), 32768);
  ExpectLimits(bits16, 0, 65535, 0, 65535);
}

// IST8310 datasheet table 1: 0.3 µT/LSB, ±1600 µT (x, y); ArduPilot AP_Compass_IST8310 drops
// counts beyond 1600 / 0.3 + 1.
TEST(SensorRegistryTest, Ist8310) {
  const SensorChain chain = Chain("ist8310");
  EXPECT_DOUBLE_EQ(chain.sensitivity_ut_per_lsb(), 0.3);
  EXPECT_DOUBLE_EQ(chain.range_gauss() * kUtPerGauss, 1600);
  ExpectLimits(chain, -32768, 32767, -5334, 5334);
}

// Bosch's BMM050/BMM150 driver: compensated output 16 LSB/µT, -32768 on overflow.
TEST(SensorRegistryTest, Bmm150) {
  const SensorChain chain = Chain("bmm150");
  EXPECT_DOUBLE_EQ(chain.sensitivity_ut_per_lsb(), 1.0 / 16);
  EXPECT_EQ(chain.spec().overflow_value, -32768);
  EXPECT_TRUE(chain.IsSaturated(Eigen::Vector3d(0, -32768, 0)));
}

// BNO055 datasheet 3.6.5.6: 1 µT = 16 LSB.
TEST(SensorRegistryTest, Bno055) {
  EXPECT_DOUBLE_EQ(Chain("bno055").sensitivity_ut_per_lsb(), 1.0 / 16);
}

// RM3100 user manual table 3-1: 38/75/113 LSB/µT at 100/200/300 cycles, 200 at power-on;
// 24-bit output.
TEST(SensorRegistryTest, Rm3100) {
  EXPECT_DOUBLE_EQ(Chain("rm3100").sensitivity_ut_per_lsb(), 1.0 / 75);
  EXPECT_DOUBLE_EQ(Chain("rm3100_cc100").sensitivity_ut_per_lsb(), 1.0 / 38);
  EXPECT_DOUBLE_EQ(Chain("rm3100_cc300").sensitivity_ut_per_lsb(), 1.0 / 113);
  ExpectLimits(Chain("rm3100"), -8388608, 8388607, -8388608, 8388607);
}

TEST(SensorRegistryTest, NamesAreCaseInsensitiveAndAliasesAreNamed) {
  const SensorAlias* alias = nullptr;
  const SensorSpec* spec = FindSensor("MPU9250", &alias);
  ASSERT_NE(spec, nullptr);
  EXPECT_EQ(spec->model, SensorModel::kAk8963);
  ASSERT_NE(alias, nullptr);
  EXPECT_EQ(std::string(alias->name), "mpu9250");
  spec = FindSensor("hmc5883l", &alias);
  ASSERT_NE(spec, nullptr);
  EXPECT_EQ(alias, nullptr);
  EXPECT_EQ(FindSensor("hmc5883"), nullptr);
}

TEST(SensorRegistryTest, SuggestsANearNameOnly) {
  EXPECT_EQ(SuggestSensorName("hmc5883"), "hmc5883l");   // A missing letter.
  EXPECT_EQ(SuggestSensorName("HMC5833L"), "hmc5883l");  // Two transposed digits.
  EXPECT_EQ(SuggestSensorName("mmc5983"), "mmc5983ma");  // A prefix.
  EXPECT_EQ(SuggestSensorName("mpu9205"), "mpu9255");    // One substitution.
  EXPECT_EQ(SuggestSensorName("bosch"), "");             // Nothing near.
  EXPECT_EQ(SuggestSensorName("x"), "");
  const std::string known = KnownSensorNames();
  for (const SensorSpec& spec : SensorTable()) {
    EXPECT_NE(known.find(spec.name), std::string::npos) << spec.name;
  }
  EXPECT_NE(known.find("ak8963 (mpu9250, mpu9255)"), std::string::npos) << known;
}

}  // namespace
}  // namespace ironfit
