#include "solver/residual_stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/test_sphere.h"

namespace ironfit {
namespace {

TEST(ResidualStatsTest, KnownValues) {
  const ResidualStats s = ComputeResidualStats({1, -1, 1, -1, 2, -2}, 50.0);
  EXPECT_EQ(s.count, 6u);
  EXPECT_DOUBLE_EQ(s.mean_ut, 0.0);
  EXPECT_DOUBLE_EQ(s.rms_ut, std::sqrt(12.0 / 6));
  EXPECT_DOUBLE_EQ(s.stddev_ut, std::sqrt(12.0 / 6));
  EXPECT_DOUBLE_EQ(s.max_abs_ut, 2.0);
  EXPECT_DOUBLE_EQ(s.rms_percent, 100.0 * std::sqrt(2.0) / 50.0);
}

TEST(ResidualStatsTest, MeanAndStddevCompose) {
  const ResidualStats s = ComputeResidualStats({3, 5, 3, 5}, 10.0);
  EXPECT_DOUBLE_EQ(s.mean_ut, 4.0);
  EXPECT_DOUBLE_EQ(s.stddev_ut, 1.0);
  EXPECT_NEAR(s.rms_ut * s.rms_ut, s.mean_ut * s.mean_ut + s.stddev_ut * s.stddev_ut, 1e-12);
}

// Nearest rank: of 1..20 the 95th percentile is the 19th value; of 1..100 the 95th.
TEST(ResidualStatsTest, Percentile95IsNearestRank) {
  std::vector<double> twenty;
  for (int i = 20; i >= 1; --i) twenty.push_back(i % 2 ? i : -i);
  EXPECT_DOUBLE_EQ(ComputeResidualStats(twenty, 1.0).p95_abs_ut, 19.0);
  std::vector<double> hundred;
  for (int i = 1; i <= 100; ++i) hundred.push_back(i);
  EXPECT_DOUBLE_EQ(ComputeResidualStats(hundred, 1.0).p95_abs_ut, 95.0);
  EXPECT_DOUBLE_EQ(ComputeResidualStats({7.0}, 1.0).p95_abs_ut, 7.0);
}

// The parallel one-pass statistics and the bucketed 95th percentile agree with the plain
// two-pass formulas and with sorting, also with ties, a dominant mean and heavy tails.
TEST(ResidualStatsTest, FastStatisticsMatchTheDefinitions) {
  std::vector<double> r;
  for (int i = 0; i < 300000; ++i) r.push_back(1000.0 + std::sin(i * 0.37) * ((i % 97) / 10.0));
  for (int i = 0; i < 5000; ++i) r.push_back(1000.5);
  r.push_back(-1e6);
  const ResidualStats fast = ComputeResidualStats(r, 48.0, 2);
  double mean = 0.0;
  for (double x : r) mean += x;
  mean /= r.size();
  double centered = 0.0;
  double squares = 0.0;
  for (double x : r) {
    centered += (x - mean) * (x - mean);
    squares += x * x;
  }
  std::vector<double> abs_r;
  for (double x : r) abs_r.push_back(std::abs(x));
  EXPECT_NEAR(fast.mean_ut, mean, 1e-9 * std::abs(mean));
  EXPECT_NEAR(fast.stddev_ut, std::sqrt(centered / r.size()), 1e-9 * fast.stddev_ut);
  EXPECT_NEAR(fast.rms_ut, std::sqrt(squares / r.size()), 1e-9 * fast.rms_ut);
  EXPECT_EQ(fast.max_abs_ut, 1e6);
  EXPECT_EQ(fast.p95_abs_ut, NearestRank(abs_r, 0.95));
  EXPECT_EQ(ComputeResidualStats(r, 48.0, 1).p95_abs_ut, fast.p95_abs_ut);
}

// The exact percentile is selected within a window guessed from every n/4096-th value; values
// laid out so that the guess sees only zeros still give the exact nearest rank.
TEST(ResidualStatsTest, AWindowThatMissesStillGivesTheExactPercentile) {
  std::vector<double> r(4096 * 50);
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = i % 50 == 0 ? 0.0 : -1.0 - (i % 7);
  const ResidualStats stats = ComputeResidualStats(r, 48.0, 2);
  EXPECT_EQ(stats.p95_abs_ut, 7.0);  // The top 1/7 of the non-zero 98 % are 7.
  std::vector<double> abs_r;
  for (double x : r) abs_r.push_back(std::abs(x));
  EXPECT_EQ(stats.p95_abs_ut, NearestRank(abs_r, 0.95));
}

TEST(ResidualStatsTest, NearestRankMatchesSorting) {
  std::vector<double> values;
  for (int i = 0; i < 100000; ++i) values.push_back(std::pow((i * 7919) % 100003 / 1000.0, 3));
  for (int i = 0; i < 5000; ++i) values.push_back(2.5);
  values.push_back(1e9);
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  for (double fraction : {0.01, 0.5, 0.95, 0.999, 1.0}) {
    const std::size_t rank = static_cast<std::size_t>(std::ceil(fraction * sorted.size())) - 1;
    EXPECT_EQ(NearestRank(values, fraction), sorted[rank]) << fraction;
  }
  EXPECT_EQ(NearestRank({3.0, 3.0, 3.0}, 0.95), 3.0);
}

TEST(ResidualStatsTest, EmptyIsAllZero) {
  const ResidualStats s = ComputeResidualStats({}, 1.0);
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.rms_ut, 0.0);
}

TEST(ResidualStatsTest, PerfectCalibrationHasZeroResiduals) {
  Calibration truth;
  truth.offset_ut = Eigen::Vector3d(5, -3, 20);
  truth.soft_iron << 1.1, 0.05, 0.0, 0.05, 0.95, 0.02, 0.0, 0.02, 1.0;
  truth.radius_ut = 48.0;
  const std::vector<double> residuals =
      SphereResiduals(Distort(FibonacciSphere(500), truth), truth);
  const ResidualStats s = ComputeResidualStats(residuals, truth.radius_ut);
  EXPECT_LT(s.max_abs_ut, 1e-10);
  // Scaling the matrix by 1 % makes every residual +1 % of the radius.
  Calibration scaled = truth;
  scaled.soft_iron *= 1.01;
  const ResidualStats off = ComputeResidualStats(
      SphereResiduals(Distort(FibonacciSphere(500), truth), scaled), truth.radius_ut);
  EXPECT_NEAR(off.mean_ut, 0.48, 1e-9);
  EXPECT_NEAR(off.stddev_ut, 0.0, 1e-9);
  EXPECT_NEAR(off.rms_percent, 1.0, 1e-9);
}

}  // namespace
}  // namespace ironfit
