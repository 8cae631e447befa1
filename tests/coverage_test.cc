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

// Directions of a full sphere with every direction within hole_deg of hole_centre left out.
std::vector<Eigen::Vector3d> SphereWithHole(const Eigen::Vector3d& hole_centre, double hole_deg) {
  const double cos_hole = std::cos(hole_deg * M_PI / 180.0);
  std::vector<Eigen::Vector3d> kept;
  for (const Eigen::Vector3d& u : FibonacciSphere(20000)) {
    if (u.dot(hole_centre.normalized()) < cos_hole) kept.push_back(u);
  }
  return kept;
}

// The direction a partial-gap advice names ("... within about 30° of +Y and -Z: ..."), as a unit
// vector summed from its axes, read here from the words so that the test checks the text; or
// the axis of a whole-axis message ("... along -Z: ...").
Eigen::Vector3d NamedDirectionOf(const std::string& advice) {
  const std::size_t along = advice.find(" along ");
  const std::size_t of = along != std::string::npos ? along + 7 : advice.find("° of ") + 5;
  const std::size_t colon = advice.find(':', of);
  EXPECT_NE(colon, std::string::npos) << advice;
  const std::string name = advice.substr(of, colon - of);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i + 1 < name.size(); ++i) {
    if (name[i] != '+' && name[i] != '-') continue;
    sum[name[i + 1] - 'X'] += name[i] == '+' ? 1.0 : -1.0;
  }
  return sum.normalized();
}

int StatedHoleDeg(const std::string& advice) {
  return std::stoi(advice.substr(advice.find("within about ") + 13));
}

// A whole sphere, sampled sparsely (2000 directions, 20 a cell), gets no advice at all.
TEST(CoverageTest, AFullSphereGetsNoAdvice) {
  const Coverage100 coverage = ComputeCoverage(FibonacciSphere(2000));
  EXPECT_EQ(coverage.fraction, 1.0);
  EXPECT_TRUE(coverage.missing.empty()) << coverage.missing[0];
}

// A 40° hole between -Z and +Y, too small for any whole-axis message, is named by the two axes
// with the motion that fills it and a radius no larger than the hole's.
TEST(CoverageTest, APartialGapIsNamedByTheAxesItLiesBetween) {
  const Coverage100 coverage = ComputeCoverage(SphereWithHole(Eigen::Vector3d(0, 1, -1), 40.0));
  ASSERT_EQ(coverage.missing.size(), 1u);
  const std::string& advice = coverage.missing[0];
  EXPECT_NE(advice.find("no samples with the field within about "), std::string::npos) << advice;
  EXPECT_NE(advice.find("° of +Y and -Z: tilt the device so that the direction midway between "
                        "its +Y and -Z axes points straight down and turn it once about the "
                        "vertical"),
            std::string::npos)
      << advice;
  EXPECT_EQ(advice.find("along"), std::string::npos) << advice;
  // The empty cells lie inside the hole, so the cap of their area is never larger than it; and
  // it is at least the 20° cap of the three cells the advice needs.
  EXPECT_LE(StatedHoleDeg(advice), 40) << advice;
  EXPECT_GE(StatedHoleDeg(advice), 20) << advice;
}

// Holes about arbitrary directions: the advice names a direction within the grid's resolution
// of the hole's centre. The 26 named directions leave no direction farther than 27.5° from one
// (measured over 100000 random directions), and the empty cells' centre is off the hole's by
// less than a cell's radius, 11.5° (the cap of a cell's area, acos(1 − 2/100)): 39°.
TEST(CoverageTest, TheNamedDirectionIsTheHoleWithinTheGridResolution) {
  std::mt19937 random(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d centre =
        Eigen::Vector3d(gauss(random), gauss(random), gauss(random)).normalized();
    const Coverage100 coverage = ComputeCoverage(SphereWithHole(centre, 45.0));
    ASSERT_FALSE(coverage.missing.empty()) << centre.transpose();
    // The largest hole is said first: a whole-axis message when the hole covers most of an
    // axis's 45° cap, else a partial gap.
    const std::string& advice = coverage.missing[0];
    const double angle_deg = std::acos(NamedDirectionOf(advice).dot(centre)) * 180.0 / M_PI;
    EXPECT_LE(angle_deg, 39.0) << advice << " for a hole about " << centre.transpose();
  }
}

}  // namespace
}  // namespace ironfit
