// The direction comparisons of solver/sphere_directions.h against std::atan2: the branch-free
// arctangent that makes them vectorise must give the angles the library's would, to a few units
// in the last place, over every range of its argument and every angle from 0° to 180°.
#include "solver/sphere_directions.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "tests/testing.h"

namespace ironfit {
namespace {

TEST(SphereDirectionsTest, AtanIsWithinTwoUlpsOfTheLibrarysEverywhere) {
  double worst_ulps = 0.0;
  // A logarithmic sweep from 1e-300 to 1e300, dense around the two reduction boundaries
  // (0.66 and tan 3π/8) where Cephes' reduction changes branch.
  for (double x = 1e-300; x < 1e300; x *= 1.001) {
    worst_ulps = std::max(worst_ulps, UlpsApart(AtanOfNonNegative(x), std::atan(x)));
  }
  for (double x = 0.5; x < 3.0; x += 1e-6) {
    worst_ulps = std::max(worst_ulps, UlpsApart(AtanOfNonNegative(x), std::atan(x)));
  }
  EXPECT_LE(worst_ulps, 2.0);
  EXPECT_EQ(AtanOfNonNegative(0.0), 0.0);
  EXPECT_DOUBLE_EQ(AtanOfNonNegative(std::numeric_limits<double>::infinity()), M_PI_2);
}

// CompareDirections as it was written before the vectorised angles: std::atan2 per direction.
DirectionDifference CompareWithAtan2(const Calibration& reference, const Calibration& other,
                                     int directions) {
  DirectionDifference difference;
  double sum_squares = 0.0;
  for (const Eigen::Vector3d& u : FibonacciSphere(directions)) {
    const Eigen::Vector3d m = reference.Unapply(reference.radius_ut * u);
    const Eigen::Vector3d w = other.Apply(m);
    const double angle = std::atan2(u.cross(w).norm(), u.dot(w)) * 180.0 / M_PI;
    difference.max_deg = std::max(difference.max_deg, angle);
    sum_squares += angle * angle;
  }
  difference.rms_deg = std::sqrt(sum_squares / directions);
  return difference;
}

Calibration RandomCalibration(std::mt19937* random, double offset_spread_ut, double skew) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Calibration c;
  for (int i = 0; i < 3; ++i) c.offset_ut[i] = offset_spread_ut * normal(*random);
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 9; ++i) a.data()[i] += skew * normal(*random);
  c.soft_iron = 0.5 * (a + a.transpose());
  c.radius_ut = 48.0;
  return c;
}

TEST(SphereDirectionsTest, ComparisonsGiveTheAnglesAtan2Gives) {
  std::mt19937 random(7);
  // Near calibrations (angles of hundredths of a degree, as two fits of one recording), far
  // ones (tens of degrees: min/max against a fit under strong soft iron) and ones whose offsets
  // exceed the field (angles up to 180°, the branch beyond 90°).
  const double offsets_ut[3] = {0.05, 5.0, 80.0};
  const double skews[3] = {1e-4, 0.1, 0.3};
  for (int k = 0; k < 3; ++k) {
    for (int trial = 0; trial < 20; ++trial) {
      const Calibration reference = RandomCalibration(&random, 10.0, 0.1);
      Calibration other = reference;
      const Calibration change = RandomCalibration(&random, offsets_ut[k], skews[k]);
      other.offset_ut += change.offset_ut;
      other.soft_iron = change.soft_iron * reference.soft_iron;
      const DirectionDifference fast = CompareDirections(reference, other);
      const DirectionDifference slow = CompareWithAtan2(reference, other, 2000);
      // The two differ only in rounding: one product instead of three, and the arctangent.
      EXPECT_NEAR(fast.max_deg, slow.max_deg, 1e-12 * slow.max_deg + 1e-13);
      EXPECT_NEAR(fast.rms_deg, slow.rms_deg, 1e-12 * slow.rms_deg + 1e-13);
      if (k == 2 && trial == 0) {
        EXPECT_GT(slow.max_deg, 90.0);
      }
    }
  }
  const Calibration same = RandomCalibration(&random, 10.0, 0.1);
  EXPECT_NEAR(CompareDirections(same, same).max_deg, 0.0, 1e-6);
}

}  // namespace
}  // namespace ironfit
