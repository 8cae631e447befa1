#include "pipeline/imu_samples.h"

#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "solver/calibration_error.h"
#include "solver/imu_calibration.h"
#include "solver/synthetic.h"
#include "tests/test_chain.h"

namespace ironfit {
namespace {

SampleTable Table(const std::string& text, SamplesCsvOptions options = {}) {
  std::istringstream in(text);
  SampleTable table;
  EXPECT_TRUE(ReadSamplesCsv(in, "t.csv", options, &table).ok());
  return table;
}

TEST(ImuSamplesTest, SaturatedSamplesAreCountedNotKept) {
  const SensorChain chain = MakeChain(SensorModel::kAk8963, {176, 128, 128});
  SamplesCsvOptions csv;
  csv.find_overflow_column = true;
  const SampleTable table =
      Table("x,y,z,hofl\n100,0,0,0\n32760,0,0,0\n5,5,5,1\n-32767,1,1,0\n200,0,0,0\n", csv);
  const std::vector<ImuSamples> imus = SplitByImu(table, chain);
  ASSERT_EQ(imus.size(), 1u);
  EXPECT_EQ(imus[0].name, "0");
  EXPECT_EQ(imus[0].read, 5u);
  EXPECT_EQ(imus[0].saturated, 3u);  // At the limit, beyond it, and flagged by HOFL.
  ASSERT_EQ(imus[0].field_ut.size(), 2u);
  EXPECT_DOUBLE_EQ(imus[0].field_ut[0].x(), 100 * (176 + 128) / 256.0 * 0.15);
  EXPECT_EQ(imus[0].rows, (std::vector<uint32_t>{0, 4}));
  EXPECT_EQ(table.LineOf(imus[0].rows[1]), 6);
  EXPECT_EQ(table.values[imus[0].rows[1]], Eigen::Vector3d(200, 0, 0));
}

// Handing the table over converts in place and gives the same samples and rows.
TEST(ImuSamplesTest, HandingTheTableOverGivesTheSameSamples) {
  const SensorChain chain = MakeChain(SensorModel::kAk8963, {176, 128, 128});
  for (const std::string& text : {std::string("x,y,z\n100,0,0\n32760,0,0\n7,8,9\n"),
                                  std::string("x,y,z\n100,0,0\n5,6,7\n7,8,9\n")}) {
    SampleTable table = Table(text);
    const std::vector<ImuSamples> copied = SplitByImu(table, chain);
    const std::vector<ImuSamples> moved = SplitByImu(std::move(table), chain);
    ASSERT_EQ(moved.size(), 1u);
    EXPECT_EQ(moved[0].field_ut, copied[0].field_ut);
    EXPECT_EQ(moved[0].saturated, copied[0].saturated);
    for (std::size_t i = 0; i < moved[0].field_ut.size(); ++i) {
      EXPECT_EQ(moved[0].RowOf(i), copied[0].RowOf(i));
    }
  }
}

TEST(ImuSamplesTest, SplitsByImuInOrderOfAppearance) {
  SamplesCsvOptions csv;
  csv.imu_column = "id";
  const SampleTable table = Table("id,x,y,z\n7,1,0,0\n3,2,0,0\n7,3,0,0\n", csv);
  const std::vector<ImuSamples> imus = SplitByImu(table, SensorChain());
  ASSERT_EQ(imus.size(), 2u);
  EXPECT_EQ(imus[0].name, "7");
  EXPECT_EQ(imus[0].field_ut.size(), 2u);
  EXPECT_EQ(imus[0].field_ut[1].x(), 3.0);
  EXPECT_EQ(imus[1].name, "3");
  EXPECT_EQ(imus[1].rows, (std::vector<uint32_t>{1}));
}

SensorChain ChainOf(SensorModel model, double range_gauss = 0.0) {
  SensorOptions options;
  options.model = model;
  options.range_gauss = range_gauss;
  SensorChain chain;
  EXPECT_TRUE(SensorChain::Create(options, &chain).ok());
  return chain;
}

Status ReadWith(const SensorChain& chain, const std::string& text, SampleTable* table) {
  return ReadSamplesCsvText(text, "t.csv", CsvOptionsForSensor(chain), table);
}

// HMC5883L data output registers: -2048..2047, and -4096 when the ADC overflows. The reader
// takes -4096 and nothing beyond; the split counts it saturated.
TEST(ImuSamplesTest, Hmc5883lOverflowValuePassesTheReaderAndIsSaturated) {
  const SensorChain chain = ChainOf(SensorModel::kHmc5883l);
  SampleTable table;
  ASSERT_TRUE(ReadWith(chain, "x,y,z\n100,200,300\n-4096,5,5\n7,-4096,-4096\n", &table).ok());
  const std::vector<ImuSamples> imus = SplitByImu(table, chain);
  EXPECT_EQ(imus[0].saturated, 2u);
  EXPECT_EQ(imus[0].field_ut.size(), 1u);
  for (const char* beyond : {"x,y,z\n1,2,-4097\n", "x,y,z\n2048,0,0\n"}) {
    SampleTable refused;
    const Status status = ReadWith(chain, beyond, &refused);
    EXPECT_FALSE(status.ok()) << beyond;
    EXPECT_NE(status.message().find("the HMC5883L's output counts at ±1.3 G (-4096 on overflow)"),
              std::string::npos)
        << status.message();
  }
}

// QMC5883L status register 06H bit 1, OVL, in a column named ovl.
TEST(ImuSamplesTest, Qmc5883lOvlColumnMarksSaturatedRows) {
  const SensorChain chain = ChainOf(SensorModel::kQmc5883l);
  SampleTable table;
  ASSERT_TRUE(ReadWith(chain, "x,y,z,ovl\n100,0,0,0\n200,0,0,1\n300,0,0,0\n", &table).ok());
  EXPECT_EQ(table.overflow_column, "ovl");
  const std::vector<ImuSamples> imus = SplitByImu(table, chain);
  EXPECT_EQ(imus[0].saturated, 1u);
  EXPECT_EQ(imus[0].rows, (std::vector<uint32_t>{0, 2}));
}

TEST(ImuSamplesTest, OnlyChipsWithTheLegacyFormulaGetOne) {
  EXPECT_TRUE(FirmwareOptionsForSensor(MakeChain(SensorModel::kAk8963)).has_value());
  EXPECT_TRUE(FirmwareOptionsForSensor(MakeChain(SensorModel::kLis2mdl)).has_value());
  EXPECT_FALSE(FirmwareOptionsForSensor(ChainOf(SensorModel::kHmc5883l)).has_value());
  EXPECT_FALSE(FirmwareOptionsForSensor(ChainOf(SensorModel::kAk09916)).has_value());
  EXPECT_FALSE(FirmwareOptionsForSensor(SensorChain()).has_value());
}

// Synthetic counts of `chain` as a CSV, with `sentinels` rows given `sentinel` on one axis;
// read, split and fitted as `ironfit fit` does.
struct CountsFit {
  ImuCalibration result;
  std::size_t saturated = 0;
};

CountsFit FitCounts(const SensorChain& chain, uint64_t seed, int sentinels, double sentinel) {
  SyntheticOptions o;
  o.samples = 5000;
  o.distortion = DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), Eigen::Vector3d(20, -30, 45));
  o.seed = seed;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  std::mt19937_64 random(seed);
  std::ostringstream csv;
  csv << "x,y,z\n";
  for (std::size_t i = 0; i < data.field_ut.size(); ++i) {
    Eigen::Vector3d raw = chain.ToRaw(data.field_ut[i]);
    for (int k = 0; k < 3; ++k) raw[k] = std::round(raw[k]);
    // Every 160th row of the first 30 * 160: spread over the sphere, not one patch.
    if (static_cast<int>(i / 160) < sentinels && i % 160 == 0) raw[random() % 3] = sentinel;
    csv << raw.x() << "," << raw.y() << "," << raw.z() << "\n";
  }
  SampleTable table;
  const Status status = ReadWith(chain, csv.str(), &table);
  EXPECT_TRUE(status.ok()) << status.message();
  const std::vector<ImuSamples> imus = SplitByImu(std::move(table), chain);
  SampleCounts counts;
  counts.read = imus[0].read;
  counts.saturated = imus[0].saturated;
  CalibrateOptions options;
  options.truth = data.truth;
  return {CalibrateImu("0", imus[0].field_ut, counts, options), imus[0].saturated};
}

// The fit meets the accuracy its own uncertainty claims (the bounds of counts_fit_test.cc: the
// quantisation of every chip here is below 0.1 µT/LSB / √12 = 0.03 µT, beside 0.3 µT noise).
void ExpectAccurate(const ImuCalibration& result, const std::string& what) {
  ASSERT_TRUE(result.status.ok()) << what << ": " << result.status.message();
  ASSERT_TRUE(result.fit_truth_error.has_value()) << what;
  EXPECT_LE(result.fit_truth_error->direction.max_deg, 0.05) << what;
  EXPECT_LE(result.fit_truth_error->direction.max_deg, 4 * result.fit.direction_uncertainty.max_deg)
      << what;
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(result.fit_truth_error->offset_error_ut[i]),
              4 * result.fit.offset_stddev_ut[i])
        << what;
  }
}

TEST(ImuSamplesTest, Hmc5883lFileWithOverflowSentinelsFitsAsTheCleanOne) {
  const SensorChain chain = ChainOf(SensorModel::kHmc5883l);
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const CountsFit clean = FitCounts(chain, seed, 0, 0);
    const CountsFit with_sentinels = FitCounts(chain, seed, 30, -4096);
    EXPECT_EQ(clean.saturated, 0u);
    EXPECT_EQ(with_sentinels.saturated, 30u) << "seed " << seed;
    EXPECT_EQ(with_sentinels.result.samples.saturated, 30u);
    ExpectAccurate(clean.result, "clean, seed " + std::to_string(seed));
    ExpectAccurate(with_sentinels.result, "sentinels, seed " + std::to_string(seed));
    // 30 of 5000 samples fewer move the offset by about √(30/5000) = 0.08 of its σ: within one σ.
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(with_sentinels.result.fit.calibration.offset_ut[i] -
                         clean.result.fit.calibration.offset_ut[i]),
                clean.result.fit.offset_stddev_ut[i])
          << "seed " << seed;
    }
  }
}

TEST(ImuSamplesTest, CountsOfOtherChipsFitBackToTheTruth) {
  const SensorChain chains[] = {ChainOf(SensorModel::kQmc5883l, 8),
                                ChainOf(SensorModel::kMmc5983ma), ChainOf(SensorModel::kRm3100),
                                ChainOf(SensorModel::kLis3mdl, 16)};
  for (const SensorChain& chain : chains) {
    const CountsFit fit = FitCounts(chain, 7, 0, 0);
    EXPECT_EQ(fit.saturated, 0u) << chain.Describe();
    ExpectAccurate(fit.result, chain.Describe());
  }
}

}  // namespace
}  // namespace ironfit
