// The one-pass summaries of raw, min/max and fit against their definitions: the residuals
// |S·(m − b)| − R of the samples not excluded, through ComputeResidualStats (whose exact
// percentile is itself checked against sorting), and ComputeCoverage of the calibrated samples.
#include "solver/method_summaries.h"

#include <gtest/gtest.h>

#include <random>

#include "solver/minmax.h"
#include "solver/synthetic.h"
#include "tests/test_sphere.h"

namespace ironfit {
namespace {

void ExpectSameStats(const ResidualStats& fast, const ResidualStats& reference,
                     const std::string& label) {
  EXPECT_EQ(fast.count, reference.count) << label;
  EXPECT_NEAR(fast.mean_ut, reference.mean_ut, 1e-9 * std::abs(reference.rms_ut)) << label;
  EXPECT_NEAR(fast.rms_ut, reference.rms_ut, 1e-9 * reference.rms_ut) << label;
  EXPECT_NEAR(fast.stddev_ut, reference.stddev_ut, 1e-9 * reference.rms_ut) << label;
  EXPECT_EQ(fast.max_abs_ut, reference.max_abs_ut) << label;
  EXPECT_EQ(fast.p95_abs_ut, reference.p95_abs_ut) << label;
  EXPECT_NEAR(fast.rms_percent, reference.rms_percent, 1e-9 * reference.rms_percent) << label;
}

// Residuals and calibrated vectors of the samples not excluded.
void Reference(const std::vector<Eigen::Vector3d>& samples, const Calibration& calibration,
               const std::vector<uint8_t>& excluded, ResidualStats* stats, Coverage100* coverage) {
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (excluded.empty() || !excluded[i]) kept.push_back(calibration.Apply(samples[i]));
  }
  std::vector<double> residuals;
  for (const Eigen::Vector3d& c : kept) residuals.push_back(c.norm() - calibration.radius_ut);
  *stats = ComputeResidualStats(residuals, calibration.radius_ut);
  *coverage = ComputeCoverage(kept);
}

// On two threads (over 100,000 samples), a half-sphere so that coverage is not trivially
// full, 2 % spikes, and every 7th sample and a run of 3,000 excluded.
TEST(MethodSummariesTest, MatchTheDefinitions) {
  SyntheticOptions o = StandardSynthetic(150000, Eigen::Vector3d(20, -30, 45), 7);
  o.coverage = Coverage::kHemisphere;
  o.outlier_fraction = 0.02;
  const SyntheticSamples data = MakeSyntheticSamples(o);
  MinMaxCalibration minmax;
  ASSERT_TRUE(ComputeMinMax(data.field_ut, &minmax).ok());
  const Calibration minmax_calibration = minmax.AsCalibration();
  Calibration fit = data.truth;
  fit.offset_ut += Eigen::Vector3d(0.1, -0.2, 0.05);  // Not exact: residuals are not all noise.
  std::vector<uint8_t> excluded(data.field_ut.size(), 0);
  for (std::size_t i = 0; i < excluded.size(); i += 7) excluded[i] = 1;
  for (std::size_t i = 70000; i < 73000; ++i) excluded[i] = 1;

  for (const bool exclude : {false, true}) {
    const std::vector<uint8_t> mask = exclude ? excluded : std::vector<uint8_t>();
    const std::string label = exclude ? "with excluded samples" : "all samples";
    const MethodSummaries fast =
        SummarizeMethods(data.field_ut, minmax_calibration, &fit, &mask, 2);
    ResidualStats stats;
    Coverage100 coverage;
    Reference(data.field_ut, fit, mask, &stats, &coverage);
    ExpectSameStats(fast.fit, stats, label + ", fit");
    EXPECT_EQ(fast.fit_coverage.counts, coverage.counts) << label;
    EXPECT_LT(fast.fit_coverage.fraction, 1.0) << label;  // Spikes reach some of the rest.
    Reference(data.field_ut, minmax_calibration, mask, &stats, &coverage);
    ExpectSameStats(fast.minmax, stats, label + ", min/max");
    EXPECT_EQ(fast.minmax_coverage.counts, coverage.counts) << label;
    Calibration offset_only = minmax_calibration;
    offset_only.soft_iron.setIdentity();
    Reference(data.field_ut, offset_only, mask, &stats, &coverage);
    ExpectSameStats(fast.raw, stats, label + ", raw");

    const MethodSummaries without_fit =
        SummarizeMethods(data.field_ut, minmax_calibration, nullptr, &mask, 1);
    ExpectSameStats(without_fit.minmax, fast.minmax, label + ", min/max without a fit");
    EXPECT_EQ(without_fit.fit.count, 0u);
  }
}

// Samples laid out so that the subsample that guesses the percentile's window sees only
// samples on the sphere, while the others are 10 % outside: the percentile is still exact.
TEST(MethodSummariesTest, AMisleadingSubsampleStillGivesTheExactPercentile) {
  Calibration unit;
  unit.offset_ut.setZero();
  unit.soft_iron.setIdentity();
  unit.radius_ut = 50.0;
  std::vector<Eigen::Vector3d> samples;
  for (int i = 0; i < 4096 * 40; ++i) {
    const double z = -1.0 + 2.0 * ((i * 7919) % 4096 + 0.5) / 4096.0;
    const double phi = i * 2.399963;
    const Eigen::Vector3d u(std::sqrt(1 - z * z) * std::cos(phi),
                            std::sqrt(1 - z * z) * std::sin(phi), z);
    samples.push_back(u * (i % 40 == 0 ? 50.0 : 55.0 + (i % 3)));
  }
  const std::vector<uint8_t> none;
  const MethodSummaries fast = SummarizeMethods(samples, unit, &unit, &none, 2);
  ResidualStats stats;
  Coverage100 coverage;
  Reference(samples, unit, none, &stats, &coverage);
  ExpectSameStats(fast.fit, stats, "misleading subsample");
  EXPECT_NEAR(fast.fit.p95_abs_ut, 7.0, 1e-9);
}

TEST(MethodSummariesTest, NoSamples) {
  const Calibration calibration;
  const MethodSummaries summaries = SummarizeMethods({}, calibration, &calibration, nullptr, 2);
  EXPECT_EQ(summaries.minmax.count, 0u);
  EXPECT_EQ(summaries.fit.count, 0u);
  EXPECT_EQ(summaries.fit_coverage.fraction, 0.0);
}

}  // namespace
}  // namespace ironfit
