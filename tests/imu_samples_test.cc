#include "pipeline/imu_samples.h"

#include <gtest/gtest.h>

#include <sstream>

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

}  // namespace
}  // namespace ironfit
