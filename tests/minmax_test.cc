#include "solver/minmax.h"

#include <gtest/gtest.h>

#include "tests/test_sphere.h"

namespace ironfit {
namespace {

// The seed's ESEMPIO: x in [2, 3], y in [1, 8], z in [3, 5].
std::vector<Eigen::Vector3d> SeedExampleSamples() {
  return {{2, 1, 3}, {3, 8, 5}, {2.5, 4, 4}, {2.2, 7, 3.5}};
}

TEST(MinMaxTest, ReproducesTheSeedExample) {
  MinMaxCalibration minmax;
  ASSERT_TRUE(ComputeMinMax(SeedExampleSamples(), &minmax).ok());
  EXPECT_DOUBLE_EQ(minmax.offset_ut.x(), 2.5);
  EXPECT_DOUBLE_EQ(minmax.offset_ut.y(), 4.5);
  EXPECT_DOUBLE_EQ(minmax.offset_ut.z(), 4.0);
  EXPECT_DOUBLE_EQ(minmax.scale_ut.x(), 0.5);
  EXPECT_DOUBLE_EQ(minmax.scale_ut.y(), 3.5);
  EXPECT_DOUBLE_EQ(minmax.scale_ut.z(), 1.0);
  EXPECT_DOUBLE_EQ(minmax.average_ut, 5.0 / 3.0);
}

// X_calibrato = (X − OFF_X) / SCALE_X · AVERAGE, and the same as a Calibration.
TEST(MinMaxTest, AppliesTheSeedFormula) {
  MinMaxCalibration minmax;
  ASSERT_TRUE(ComputeMinMax(SeedExampleSamples(), &minmax).ok());
  const Eigen::Vector3d m(3, 8, 5);
  const Eigen::Vector3d calibrated = minmax.Apply(m);
  EXPECT_DOUBLE_EQ(calibrated.x(), (3 - 2.5) / 0.5 * (5.0 / 3.0));
  EXPECT_DOUBLE_EQ(calibrated.y(), (8 - 4.5) / 3.5 * (5.0 / 3.0));
  EXPECT_DOUBLE_EQ(calibrated.z(), (5 - 4.0) / 1.0 * (5.0 / 3.0));
  const Calibration as_calibration = minmax.AsCalibration();
  EXPECT_TRUE(as_calibration.Apply(m).isApprox(calibrated, 1e-15));
  EXPECT_DOUBLE_EQ(as_calibration.radius_ut, 5.0 / 3.0);
  EXPECT_TRUE(as_calibration.soft_iron.isDiagonal());
}

// An axis-aligned ellipsoid whose extremes are sampled: min/max is exact there, so the
// recovered offset and relative axis scales equal the truth to rounding.
TEST(MinMaxTest, RecoversAnAxisAlignedEllipsoid) {
  const Calibration truth =
      DiagonalTruth(Eigen::Vector3d(12.0, -30.0, 7.5), Eigen::Vector3d(1.1, 0.9, 1.0), 48.0);
  std::vector<Eigen::Vector3d> directions = FibonacciSphere(2000);
  for (int axis = 0; axis < 3; ++axis) {
    directions.push_back(Eigen::Vector3d::Unit(axis));
    directions.push_back(-Eigen::Vector3d::Unit(axis));
  }
  MinMaxCalibration minmax;
  ASSERT_TRUE(ComputeMinMax(Distort(directions, truth), &minmax).ok());
  EXPECT_TRUE(minmax.offset_ut.isApprox(truth.offset_ut, 1e-12));
  const Calibration recovered = minmax.AsCalibration();
  // Same shape up to the radius convention: S / R agrees.
  EXPECT_TRUE((recovered.soft_iron / recovered.radius_ut)
                  .isApprox(truth.soft_iron / truth.radius_ut, 1e-12));
  for (const Eigen::Vector3d& u : directions) {
    EXPECT_NEAR(recovered.Apply(truth.Unapply(truth.radius_ut * u)).norm(), recovered.radius_ut,
                1e-9);
  }
}

TEST(MinMaxTest, RefusesNoSamplesAndAFlatAxis) {
  MinMaxCalibration minmax;
  EXPECT_EQ(ComputeMinMax({}, &minmax).code(), Status::Code::kUndetermined);
  const Status flat = ComputeMinMax({{1, 2, 5}, {3, 4, 5}, {2, 1, 5}}, &minmax);
  EXPECT_EQ(flat.code(), Status::Code::kUndetermined);
  EXPECT_NE(flat.message().find("axis z"), std::string::npos) << flat.message();
}

}  // namespace
}  // namespace ironfit
