#include "solver/coverage.h"

#include <gtest/gtest.h>

#include <random>

#include "solver/sphere_directions.h"

namespace ironfit {
namespace {

// The cells have equal area: uniform directions fill each with 1 % of them, within the
// binomial noise (4σ).
TEST(CoverageTest, CellsHaveEqualArea) {
  std::mt19937 random(3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const int n = 400000;
  std::vector<Eigen::Vector3d> directions;
  for (int i = 0; i < n; ++i) directions.emplace_back(gauss(random), gauss(random), gauss(random));
  const Coverage100 coverage = ComputeCoverage(directions);
  const double expected = n / 100.0;
  const double sigma = std::sqrt(expected * 0.99);
  for (int cell = 0; cell < kCoverageCells; ++cell) {
    EXPECT_NEAR(coverage.counts[cell], expected, 4 * sigma) << "cell " << cell;
  }
  EXPECT_EQ(coverage.fraction, 1.0);
  EXPECT_TRUE(coverage.missing.empty());
}

// The cell of a direction agrees with its zone in z and its 36° sector of longitude.
TEST(CoverageTest, CellIndexMatchesZoneAndSector) {
  for (const Eigen::Vector3d& u : FibonacciSphere(5000)) {
    double phi = std::atan2(u.y(), u.x());
    if (phi < 0) phi += 2 * M_PI;
    const int sector = std::min(9, static_cast<int>(phi / (2 * M_PI) * 10));
    const int zone = std::min(9, static_cast<int>((u.z() + 1) / 2 * 10));
    EXPECT_EQ(CoverageCell(u), zone * 10 + sector) << u.transpose();
  }
  for (int cell = 0; cell < kCoverageCells; ++cell) {
    EXPECT_EQ(CoverageCell(CoverageCellCentre(cell)), cell);
  }
  EXPECT_EQ(CoverageCell(Eigen::Vector3d(1, 0, 0)) % 10, 0);
  EXPECT_EQ(CoverageCell(Eigen::Vector3d(-1, 0, 0)) % 10, 5);
}

TEST(CoverageTest, AHemisphereIsHalfAndSaysWhatIsMissing) {
  std::vector<Eigen::Vector3d> upper;
  for (const Eigen::Vector3d& u : FibonacciSphere(20000)) {
    if (u.z() >= 0) upper.push_back(u);
  }
  const Coverage100 coverage = ComputeCoverage(upper);
  EXPECT_EQ(coverage.fraction, 0.5);
  ASSERT_EQ(coverage.missing.size(), 1u);
  EXPECT_NE(coverage.missing[0].find("no samples with the field along -Z"), std::string::npos)
      << coverage.missing[0];
}

}  // namespace
}  // namespace ironfit
