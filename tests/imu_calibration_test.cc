#include "solver/imu_calibration.h"

#include <gtest/gtest.h>

#include "tests/test_sphere.h"

namespace ironfit {
namespace {

Calibration AxisAlignedTruth() {
  const Calibration truth =
      DiagonalTruth(Eigen::Vector3d(20, -10, 35), Eigen::Vector3d(1.15, 0.9, 1.0), 48.0);
  return truth;
}

SampleCounts CountsFor(std::size_t n) {
  SampleCounts counts;
  counts.read = n;
  return counts;
}

TEST(ImuCalibrationTest, MinMaxBeatsRawOnADistortedSphere) {
  const std::vector<Eigen::Vector3d> samples = Distort(FibonacciSphere(3000), AxisAlignedTruth());
  const ImuCalibration result = CalibrateImu("0", samples, CountsFor(3000), {});
  ASSERT_TRUE(result.status.ok()) << result.status.message();
  EXPECT_EQ(result.samples.used, 3000u);
  // Axis-aligned and densely sampled: min/max is near exact, raw is off by the axis ratios.
  EXPECT_LT(result.minmax_residuals.rms_percent, 0.1);
  EXPECT_GT(result.raw_residuals.rms_percent, 5.0);
  EXPECT_NEAR(result.minmax.offset_ut.x(), 20.0, 0.05);
  EXPECT_TRUE(result.warnings.empty());
}

TEST(ImuCalibrationTest, TooFewSamplesIsUndetermined) {
  const ImuCalibration result =
      CalibrateImu("a", Distort(FibonacciSphere(4), AxisAlignedTruth()), CountsFor(4), {});
  EXPECT_EQ(result.status.code(), Status::Code::kUndetermined);
  EXPECT_NE(result.status.message().find("only 4 usable samples"), std::string::npos);
}

TEST(ImuCalibrationTest, WarnsAboutUnitsSaturationAndRepeats) {
  std::vector<Eigen::Vector3d> gauss;
  for (const Eigen::Vector3d& m : Distort(FibonacciSphere(400), AxisAlignedTruth())) {
    gauss.push_back(m / 100.0);  // A file in gauss read as µT.
  }
  for (int i = 0; i < 200; ++i) gauss.push_back(gauss.front());
  SampleCounts counts = CountsFor(610);
  counts.saturated = 10;
  const ImuCalibration result = CalibrateImu("0", gauss, counts, {});
  ASSERT_TRUE(result.status.ok());
  std::string all;
  for (const std::string& w : result.warnings) all += w + "\n";
  EXPECT_NE(all.find("--input_scale"), std::string::npos) << all;
  EXPECT_NE(all.find("10 samples (1.6 %) reached the sensor's output limit"), std::string::npos)
      << all;
  EXPECT_NE(all.find("33 % of samples repeat"), std::string::npos) << all;

  // A caller that words the unit warning itself (the pipeline's input hints) turns this one off;
  // the other warnings stay.
  CalibrateOptions quiet;
  quiet.warn_radius_outside_earth = false;
  const ImuCalibration hinted = CalibrateImu("0", gauss, counts, quiet);
  ASSERT_TRUE(hinted.status.ok());
  std::string hinted_all;
  for (const std::string& w : hinted.warnings) hinted_all += w + "\n";
  EXPECT_EQ(hinted_all.find("--input_scale"), std::string::npos) << hinted_all;
  EXPECT_EQ(hinted.warnings.size() + 1, result.warnings.size()) << hinted_all;

  CalibrateOptions options;
  options.fit.field_ut = 60.0;  // The data say 48.
  const ImuCalibration off =
      CalibrateImu("0", Distort(FibonacciSphere(400), AxisAlignedTruth()), CountsFor(400), options);
  ASSERT_EQ(off.warnings.size(), 1u);
  EXPECT_NE(off.warnings[0].find("--field_ut"), std::string::npos);
}

}  // namespace
}  // namespace ironfit
