// Extreme but valid inputs (issue 5): fields from 10 µT to 4000 µT, offsets ten times the field,
// 20 samples, and a million — each still calibrated, within 4 of its own standard errors of
// the truth, through the whole per-IMU pipeline (CalibrateImu) and, for counts, through the
// command line.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "solver/calibration_error.h"
#include "solver/imu_calibration.h"
#include "solver/synthetic.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

struct Extreme {
  std::string name;
  double field_ut;
  Eigen::Vector3d offset_ut;
  double noise_ut;
  std::size_t samples;
};

class ExtremesTest : public testing::TestWithParam<Extreme> {};

TEST_P(ExtremesTest, IsCalibratedWithinFourSigma) {
  const Extreme& e = GetParam();
  SyntheticOptions o;
  o.samples = e.samples;
  o.field_ut = e.field_ut;
  o.noise_ut = e.noise_ut;
  o.offset_ut = e.offset_ut;
  o.distortion = DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), Eigen::Vector3d(20, -30, 45));
  o.seed = 3;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  SampleCounts counts;
  counts.read = data.field_ut.size();
  CalibrateOptions options;
  const ImuCalibration imu = CalibrateImu("0", data.field_ut, counts, options);
  ASSERT_TRUE(imu.status.ok()) << e.name << ": " << imu.status.message();
  const EllipsoidFit& fit = imu.fit;
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(fit.calibration.offset_ut[i] - data.truth.offset_ut[i]),
              4 * fit.offset_stddev_ut[i])
        << e.name << " offset " << i;
  }
  EXPECT_LE(CompareToTruth(data.truth, fit.calibration).direction.max_deg,
            4 * fit.direction_uncertainty.max_deg)
      << e.name;
  // The fit's residuals are the noise: σ̂ within 20 % of the simulated σ (a measurement-space
  // σ of N ≥ 20 samples; over 20 samples its own spread is about 16 %).
  EXPECT_NEAR(fit.sigma_ut, e.noise_ut, (e.samples < 100 ? 0.4 : 0.2) * e.noise_ut) << e.name;
}

// Noise in proportion to the field where the field is small or large (0.6 %, as at 48 µT with
// 0.3 µT), so that each case is as well determined as the standard one.
INSTANTIATE_TEST_SUITE_P(
    Valid, ExtremesTest,
    testing::Values(Extreme{"field_10_ut", 10.0, Eigen::Vector3d(5, -8, 2.5), 0.0625, 5000},
                    Extreme{"field_4000_ut", 4000.0, Eigen::Vector3d(500, -800, 250), 25.0, 5000},
                    Extreme{"offset_10x_field", 48.0, Eigen::Vector3d(480, -300, 200), 0.3, 5000},
                    Extreme{"offset_10x_field_4000", 4000.0, Eigen::Vector3d(40000, -25000, 1e4),
                            25.0, 5000},
                    Extreme{"twenty_samples", 48.0, Eigen::Vector3d(25, -40, 12), 0.3, 20},
                    Extreme{"a_million_samples", 48.0, Eigen::Vector3d(25, -40, 12), 0.3, 1000000}),
    [](const testing::TestParamInfo<Extreme>& info) { return info.param.name; });

// Counts at 4000 µT (26,667 of the AK8963's 32,760) through the sensor chain and the CLI.
// (Not Earth's field: the field-range gate is turned off.)
TEST(ExtremesCliTest, FourThousandMicroteslaInAk8963Counts) {
  const std::string samples = TempPath("extreme_4000.csv");
  const std::string json = TempPath("extreme_4000.json");
  const std::string binary = IRONFIT_BINARY;
  ASSERT_EQ(RunShell(binary +
                     " synth --sensor=ak8963 --field_ut=4000 --noise_ut=25 "
                     "--offset_ut=300,-200,100 --samples=5000 --output=" +
                     samples + " >/dev/null"),
            0);
  ASSERT_EQ(RunShell(binary + " fit --sensor=ak8963 --field_range_ut=0,0 --json=" + json + " " +
                     samples + " >/dev/null"),
            0);
  const nlohmann::json cal = nlohmann::json::parse(Slurp(json));
  const nlohmann::json& fit = cal["imus"][0]["fit"];
  const double offset[3] = {300, -200, 100};
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(fit["offset_ut"][i].get<double>() - offset[i]),
              4 * fit["offset_stddev_ut"][i].get<double>())
        << i;
  }
}

}  // namespace
}  // namespace ironfit
