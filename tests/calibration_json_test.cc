#include "io/calibration_json.h"

#include <gtest/gtest.h>

#include "tests/test_sphere.h"

namespace ironfit {
namespace {

TEST(CalibrationJsonTest, FollowsTheInterface) {
  const Calibration truth =
      DiagonalTruth(Eigen::Vector3d(20, -10, 35), Eigen::Vector3d(1.15, 0.9, 1.0), 48.0);
  SampleCounts counts;
  counts.read = 1010;
  counts.saturated = 10;
  std::vector<ImuCalibration> imus = {
      CalibrateImu("left", Distort(FibonacciSphere(1000), truth), counts, {}),
      CalibrateImu("right", {}, SampleCounts(), {})};
  SensorOptions options;
  options.model = SensorModel::kAk8963;
  options.asa = {176, 178, 165};
  SensorChain chain;
  ASSERT_TRUE(SensorChain::Create(options, &chain).ok());

  // Through text and back, as a user's script would read it.
  const nlohmann::json file = nlohmann::json::parse(CalibrationToJson(chain, imus).dump());
  EXPECT_EQ(file["format"], "ironfit.calibration/1");
  EXPECT_EQ(file["sensor"]["model"], "ak8963");
  EXPECT_EQ(file["sensor"]["asa"], nlohmann::json::parse("[176,178,165]"));
  EXPECT_EQ(file["sensor"]["sensitivity_ut_per_lsb"], 0.15);
  ASSERT_EQ(file["imus"].size(), 2u);

  const nlohmann::json& left = file["imus"][0];
  EXPECT_EQ(left["imu"], "left");
  EXPECT_EQ(left["samples"]["read"], 1010);
  EXPECT_EQ(left["samples"]["used"], 1000);
  EXPECT_EQ(left["samples"]["saturated"], 10);
  EXPECT_EQ(left["samples"]["outliers"], 0);
  const nlohmann::json& minmax = left["minmax"];
  const MinMaxCalibration& expected = imus[0].minmax;
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(minmax["offset_ut"][i].get<double>(), expected.offset_ut[i]);
    EXPECT_DOUBLE_EQ(minmax["scale_ut"][i].get<double>(), expected.scale_ut[i]);
    EXPECT_DOUBLE_EQ(minmax["soft_iron"][i][i].get<double>(),
                     expected.average_ut / expected.scale_ut[i]);
    for (int j = 0; j < 3; ++j) {
      if (i != j) {
        EXPECT_EQ(minmax["soft_iron"][i][j].get<double>(), 0.0);
      }
    }
  }
  EXPECT_DOUBLE_EQ(minmax["radius_ut"].get<double>(), expected.average_ut);
  EXPECT_DOUBLE_EQ(minmax["average_ut"].get<double>(), expected.average_ut);
  for (const char* key :
       {"rms_ut", "mean_ut", "stddev_ut", "max_abs_ut", "p95_abs_ut", "rms_percent"}) {
    EXPECT_TRUE(minmax["residuals"].contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(minmax["residuals"]["rms_ut"].get<double>(), imus[0].minmax_residuals.rms_ut);

  const nlohmann::json& right = file["imus"][1];
  EXPECT_FALSE(right.contains("minmax"));
  EXPECT_NE(right["error"].get<std::string>().find("usable samples"), std::string::npos);
}

}  // namespace
}  // namespace ironfit
