// A failed rms gate's likely causes (solver/rms_causes.h), each from a recording made to have
// that cause and no other: white noise, a slow disturbance, two sensors interleaved, a wrong
// unit.
#include "solver/rms_causes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "solver/synthetic.h"
#include "tests/cli_run.h"
#include "tests/testing.h"

namespace ironfit {
namespace {

constexpr const char* kNoise = "likely cause, the sensor's noise";
constexpr const char* kMagnet = "likely cause, a nearby magnet or current";

// Random directions over the whole sphere, in random order: consecutive samples independent.
std::vector<Eigen::Vector3d> WhiteSphere(double noise_ut, int samples = 5000) {
  SyntheticOptions options;
  options.samples = samples;
  options.noise_ut = noise_ut;
  options.seed = 5;
  return MakeSyntheticSamples(options).field_ut;
}

ImuCalibration Fit(const std::vector<Eigen::Vector3d>& samples) {
  SampleCounts counts;
  counts.read = samples.size();
  ImuCalibration result = CalibrateImu("0", samples, counts, CalibrateOptions());
  EXPECT_TRUE(result.fit_ok) << result.status.message();
  return result;
}

bool Says(const std::vector<std::string>& causes, const std::string& what) {
  for (const std::string& cause : causes) {
    if (cause.find(what) != std::string::npos) return true;
  }
  return false;
}

// White noise: the second-difference estimate is the noise put in. Its variance estimate has a
// relative standard error of sqrt(140 / N) / 6 (a squared second difference has variance
// 72σ⁴, and its correlations with the next two, 4/9 and 1/36 of it squared, add 17/18), 2.8 %
// for N = 5000, 1.4 % on σ: 8 % is over 5 standard errors. The lag-1 autocorrelation stays
// under 2/√N (a 5 % chance per seed; this seed is one of the 95 %), and the noise is the cause.
TEST(RmsCausesTest, WhiteNoiseIsTheSensorsNoiseAndNotAMagnet) {
  const double noise_ut = 0.4;
  const std::vector<Eigen::Vector3d> samples = WhiteSphere(noise_ut);
  const ResidualSeries series = FitResidualSeries(Fit(samples), samples);
  ASSERT_GT(series.samples, 4900u);
  EXPECT_NEAR(series.white_noise_ut, noise_ut, 0.08 * noise_ut);
  EXPECT_NEAR(series.rms_ut, noise_ut, 0.08 * noise_ut);
  EXPECT_LT(std::abs(series.lag1), series.white_lag1_limit);
  EXPECT_DOUBLE_EQ(series.white_lag1_limit, 2.0 / std::sqrt(double(series.samples)));
  const std::vector<std::string> causes = RmsGateCauses(series, "", "");
  EXPECT_TRUE(Says(causes, kNoise)) << causes[0];
  EXPECT_FALSE(Says(causes, kMagnet)) << causes[0];
}

// A disturbance of the field the device sits in (steel moved nearby, a current switched on and
// off: 3 µT swinging over 1000 samples) changes |B| with time whatever the orientation, which
// correlates the residuals in time and outweighs the 0.3 µT noise: a magnet or current, and not
// the noise.
TEST(RmsCausesTest, ASlowDisturbanceIsAMagnetOrCurrentAndNotNoise) {
  SyntheticOptions options;
  options.noise_ut = 0.3;
  options.seed = 5;
  const SyntheticSamples synthetic = MakeSyntheticSamples(options);
  std::vector<Eigen::Vector3d> samples = synthetic.field_ut;
  const Eigen::Vector3d& offset_ut = synthetic.truth.offset_ut;  // The distortion is identity.
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double swing_ut = 3.0 * std::sin(2.0 * M_PI * static_cast<double>(i) / 1000.0);
    samples[i] = offset_ut + (samples[i] - offset_ut) * (1.0 + swing_ut / options.field_ut);
  }
  const ResidualSeries series = FitResidualSeries(Fit(samples), samples);
  EXPECT_GT(series.lag1, series.white_lag1_limit);
  const std::vector<std::string> causes = RmsGateCauses(series, "", "");
  EXPECT_TRUE(Says(causes, kMagnet)) << causes[0];
  EXPECT_FALSE(Says(causes, kNoise)) << causes[0];
}

// The residual series leaves the fit's outliers out: spikes do not count as noise.
TEST(RmsCausesTest, TheSeriesLeavesTheOutliersOut) {
  std::vector<Eigen::Vector3d> samples = WhiteSphere(0.3);
  for (std::size_t i = 0; i < samples.size(); i += 100) samples[i] += Eigen::Vector3d(40, 0, 0);
  const ImuCalibration result = Fit(samples);
  ASSERT_GE(result.fit.outliers, 45u);
  const ResidualSeries series = FitResidualSeries(result, samples);
  EXPECT_EQ(series.samples, samples.size() - result.fit.outliers);
  EXPECT_NEAR(series.white_noise_ut, 0.3, 0.08 * 0.3);
}

// Nothing pointed at: one sentence that says so, with the numbers.
TEST(RmsCausesTest, NoCauseSaysSo) {
  ResidualSeries series;
  series.samples = 1000;
  series.rms_ut = 2.0;
  series.white_noise_ut = 0.5;
  series.lag1 = 0.5;  // Correlated, but explained by the direction:
  series.lag1_within_cells = 0.01;
  series.white_lag1_limit = 2.0 / std::sqrt(1000.0);
  const std::vector<std::string> causes = RmsGateCauses(series, "", "");
  ASSERT_EQ(causes.size(), 1u);
  EXPECT_NE(causes[0].find("the data point to no one cause"), std::string::npos) << causes[0];
}

std::string Csv(const std::vector<Eigen::Vector3d>& samples, double scale) {
  std::string csv = "mx,my,mz\n";
  for (const Eigen::Vector3d& m : samples) {
    csv += std::to_string(scale * m.x()) + "," + std::to_string(scale * m.y()) + "," +
           std::to_string(scale * m.z()) + "\n";
  }
  return csv;
}

std::vector<std::string> FitWarnings(const std::string& csv, const std::string& flags,
                                     const std::string& name) {
  const std::string samples = TempPath(name + ".csv");
  const std::string json = TempPath(name + ".json");
  WriteFile(samples, csv);
  const CliRun run = RunIronfit("fit " + flags + " --json=" + json + " " + samples, name);
  EXPECT_EQ(run.exit_status, 4) << run.err;  // The rms gate fails, nothing else stops the fit.
  return nlohmann::json::parse(Slurp(json))["imus"][0]["warnings"];
}

// Two sensors' rows interleaved, offsets 30 µT apart: the fit's rms fails the gate and the
// causes name two sensors mixed, with the input hint's evidence, and not the noise: residuals
// that alternate in sign are not white, however large their second differences.
TEST(RmsCausesTest, InterleavedSensorsAreTwoSensorsMixed) {
  const std::vector<Eigen::Vector3d> one = WhiteSphere(0.3, 3000);
  std::vector<Eigen::Vector3d> mixed;
  for (const Eigen::Vector3d& m : one) {
    mixed.push_back(m);
    mixed.push_back(m + Eigen::Vector3d(30, 0, 0));
  }
  const std::vector<std::string> warnings = FitWarnings(Csv(mixed, 1.0), "", "rms_two");
  EXPECT_TRUE(Says(warnings, "likely cause, two sensors mixed: alternate rows sit on two spheres"))
      << nlohmann::json(warnings).dump(1);
  EXPECT_FALSE(Says(warnings, kNoise)) << nlohmann::json(warnings).dump(1);
}

// The field written in nT/100 (480 per 48 µT): a radius far outside Earth's field is the wrong
// sensor chain, named with the unit hint; with 5 µT noise it fails the 3 % gate.
TEST(RmsCausesTest, ARadiusOutsideEarthsFieldIsTheWrongSensorChain) {
  const std::vector<std::string> warnings =
      FitWarnings(Csv(WhiteSphere(5.0, 3000), 10.0), "", "rms_unit");
  EXPECT_TRUE(Says(warnings, "likely cause, the wrong sensor chain: "))
      << nlohmann::json(warnings).dump(1);
  EXPECT_TRUE(Says(warnings, kNoise)) << nlohmann::json(warnings).dump(1);
}

}  // namespace
}  // namespace ironfit
