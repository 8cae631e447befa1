// AK8963 raw counts with realistic ASA values and saturated samples, through the sensor chain
// and the samples split, into the full fit: every saturated sample is found and left out, and
// the result in µT meets the same accuracy as clean µT data.
#include <gtest/gtest.h>

#include <random>

#include "pipeline/imu_samples.h"
#include "solver/calibration_error.h"
#include "solver/imu_calibration.h"
#include "solver/synthetic.h"
#include "tests/test_chain.h"

namespace ironfit {
namespace {

TEST(CountsFitTest, Ak8963WithAsaAndSaturation) {
  const SensorChain chain = MakeChain(SensorModel::kAk8963, {176, 178, 165});

  for (uint64_t seed = 1; seed <= 5; ++seed) {
    SyntheticOptions o;
    o.samples = 5000;
    o.distortion =
        DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), Eigen::Vector3d(20, -30, 45));
    o.seed = seed;
    const SyntheticSamples data = MakeSyntheticSamples(o);

    // Counts as the register holds them, and 2 % with one axis pinned at the output limit.
    SampleTable table;
    std::mt19937_64 random(seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::size_t saturated = 0;
    for (std::size_t i = 0; i < data.field_ut.size(); ++i) {
      Eigen::Vector3d raw = chain.ToRaw(data.field_ut[i]);
      for (int k = 0; k < 3; ++k) raw[k] = std::round(raw[k]);
      if (uniform(random) < 0.02) {
        raw[static_cast<int>(uniform(random) * 3) % 3] = chain.saturation_high();
        ++saturated;
      }
      table.values.push_back(raw);
    }
    const std::vector<ImuSamples> imus = SplitByImu(table, chain);
    ASSERT_EQ(imus.size(), 1u);
    EXPECT_EQ(imus[0].saturated, saturated) << "every saturated sample found, seed " << seed;

    SampleCounts counts;
    counts.read = imus[0].read;
    counts.saturated = imus[0].saturated;
    CalibrateOptions options;
    options.truth = data.truth;
    const ImuCalibration result = CalibrateImu("0", imus[0].field_ut, counts, options);
    ASSERT_TRUE(result.status.ok()) << result.status.message();
    ASSERT_TRUE(result.fit_truth_error.has_value());
    // Quantisation to 0.15 µT/LSB adds 0.15/√12 = 0.04 µT to the 0.3 µT noise: the same bounds.
    EXPECT_LE(result.fit_truth_error->direction.max_deg, 0.05) << "seed " << seed;
    EXPECT_LE(result.fit_truth_error->direction.max_deg,
              4 * result.fit.direction_uncertainty.max_deg);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(std::abs(result.fit_truth_error->offset_error_ut[i]),
                4 * result.fit.offset_stddev_ut[i]);
    }
    EXPECT_EQ(result.samples.saturated, saturated);
    EXPECT_EQ(result.samples.used + result.samples.outliers + saturated, 5000u);
  }
}

}  // namespace
}  // namespace ironfit
