// The one positive-definite square root (solver/positive_definite.h): a positive-definite S
// comes back as it is; an indefinite one as a symmetric positive-definite matrix that maps
// every direction to the same length, so that residuals and the outlier rule do not change.
#include "solver/positive_definite.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "solver/sphere_directions.h"

namespace ironfit {
namespace {

// A symmetric matrix with the given eigenvalues on rotated axes.
Eigen::Matrix3d WithEigenvalues(const Eigen::Vector3d& eigenvalues) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Matrix3d S = R * eigenvalues.asDiagonal() * R.transpose();
  return 0.5 * (S + S.transpose());
}

TEST(PositiveDefiniteTest, APositiveDefiniteMatrixIsReturnedAsItIs) {
  const Eigen::Matrix3d S = WithEigenvalues(Eigen::Vector3d(0.9, 1.0, 1.12));
  EXPECT_TRUE(IsPositiveDefinite(S));
  EXPECT_EQ(PositiveDefiniteForm(S), S);  // Bit for bit: a fit's S is written unchanged.
}

TEST(PositiveDefiniteTest, AnIndefiniteMatrixBecomesPositiveDefiniteWithTheSameLengths) {
  for (const Eigen::Vector3d& eigenvalues :
       {Eigen::Vector3d(-0.9, 1.0, 1.12), Eigen::Vector3d(-0.9, -1.0, 1.12),
        Eigen::Vector3d(-0.9, -1.0, -1.12)}) {
    const Eigen::Matrix3d S = WithEigenvalues(eigenvalues);
    EXPECT_FALSE(IsPositiveDefinite(S));
    const Eigen::Matrix3d root = PositiveDefiniteForm(S);
    EXPECT_TRUE(IsPositiveDefinite(root));
    EXPECT_EQ(root, root.transpose());  // The calibration file's reader checks symmetry.
    // √(S²)² = S²; the eigen-decomposition of a 3×3 matrix of norm ~1 is exact to a few tens
    // of rounding errors.
    const double tolerance = 64.0 * std::numeric_limits<double>::epsilon();
    EXPECT_LT((root * root - S * S).cwiseAbs().maxCoeff(), tolerance);
    for (const Eigen::Vector3d& d : FibonacciSphere(200)) {
      EXPECT_NEAR((root * d).norm(), (S * d).norm(), tolerance);
    }
  }
}

TEST(PositiveDefiniteTest, ASingularOrNanMatrixIsNotPositiveDefinite) {
  EXPECT_FALSE(IsPositiveDefinite(Eigen::Vector3d(0.0, 1.0, 1.0).asDiagonal().toDenseMatrix()));
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(IsPositiveDefinite(nan));
}

}  // namespace
}  // namespace ironfit
