// The chunked losses of solver/chunk_loss.h against Ceres' own: the logarithm written so that
// the Cauchy loss vectorises must be std::log to an ulp or two over its whole range, and a
// chunk must give the sum and the weights that Ceres' loss gives one residual at a time.
#include "solver/chunk_loss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tests/testing.h"

namespace ironfit {
namespace {

TEST(ChunkLossTest, LogIsWithinTwoUlpsOfTheLibrarysFromOneToTheLargestDouble) {
  double worst_ulps = 0.0;
  // Logarithmic from 1 to 1e308, and dense near 1 (where log x ≈ x − 1 is small and a relative
  // error shows most) and about √2, where the reduction changes branch.
  for (double x = 1.0; x < 1e308; x *= 1.0001) {
    worst_ulps = std::max(worst_ulps, UlpsApart(LogOfAtLeastOne(x), std::log(x)));
  }
  for (double x = 1.0; x < 1.0 + 1e-9; x = std::nextafter(x, 2.0) + 1e-14) {
    worst_ulps = std::max(worst_ulps, UlpsApart(LogOfAtLeastOne(x), std::log(x)));
  }
  for (double x = 1.3; x < 1.5; x += 1e-7) {
    worst_ulps = std::max(worst_ulps, UlpsApart(LogOfAtLeastOne(x), std::log(x)));
  }
  EXPECT_LE(worst_ulps, 2.0);
  EXPECT_EQ(LogOfAtLeastOne(1.0), 0.0);
  EXPECT_EQ(LogOfAtLeastOne(std::numeric_limits<double>::infinity()),
            std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(LogOfAtLeastOne(std::numeric_limits<double>::quiet_NaN())));
}

// Residuals from far inside the scale to far beyond it, and exact zeros.
std::vector<double> Residuals() {
  std::mt19937 random(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> r;
  for (int i = 0; i < 1000; ++i) r.push_back(normal(random) * std::pow(10.0, i % 7 - 3));
  r.push_back(0.0);
  r.push_back(1e150);
  return r;
}

void ExpectChunkIsCeres(const ChunkLoss& ours, const ceres::LossFunction& ceres_loss) {
  const std::vector<double> r = Residuals();
  std::vector<double> weight(r.size());
  const double sum = ours.EvaluateChunk(r.data(), static_cast<int>(r.size()), weight.data());
  double ceres_sum = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    double rho[3], ours_rho[3];
    ceres_loss.Evaluate(r[i] * r[i], rho);
    ours.Evaluate(r[i] * r[i], ours_rho);
    ceres_sum += rho[0];
    EXPECT_NEAR(weight[i], rho[1], 1e-15 * rho[1]) << r[i];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(ours_rho[k], rho[k], 1e-15 * std::abs(rho[k])) << r[i];
  }
  // Sums in another order: a few ulps of the sum.
  EXPECT_NEAR(sum, ceres_sum, 1e-13 * ceres_sum);
}

TEST(ChunkLossTest, CauchyChunkIsCeresCauchyLoss) {
  for (double a : {0.05, 2.3849, 300.0}) {
    ExpectChunkIsCeres(CauchyChunkLoss(a), ceres::CauchyLoss(a));
  }
}

TEST(ChunkLossTest, HuberChunkIsCeresHuberLoss) {
  for (double a : {0.05, 1.345, 300.0}) ExpectChunkIsCeres(HuberChunkLoss(a), ceres::HuberLoss(a));
}

TEST(ChunkLossTest, ANanResidualMakesTheSumNan) {
  const double r[3] = {0.1, std::numeric_limits<double>::quiet_NaN(), 0.2};
  double weight[3];
  EXPECT_TRUE(std::isnan(CauchyChunkLoss(1.0).EvaluateChunk(r, 3, weight)));
  EXPECT_TRUE(std::isnan(HuberChunkLoss(1.0).EvaluateChunk(r, 3, weight)));
}

}  // namespace
}  // namespace ironfit
