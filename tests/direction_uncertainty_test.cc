// DirectionUncertainty (solver/direction_uncertainty.h) against its definition computed the
// long way: for each direction, J = ∂c/∂θ of c = S(s)·(m − b) by central differences (exact up
// to rounding, c being linear in b and in s separately), A = J·C·Jᵀ, and the angle of
// √(tr A − uᵀ·A·u) / radius, for every model, random soft irons and random covariances.
#include "solver/direction_uncertainty.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>

namespace ironfit {
namespace {

Eigen::Vector3d Calibrated(EllipsoidModel model, const Eigen::VectorXd& theta,
                           const Eigen::Vector3d& m) {
  return SoftIronFromParameters(model, theta.data() + 3) * (m - theta.head<3>());
}

DirectionDifference ByDefinition(EllipsoidModel model, const Eigen::VectorXd& theta, double radius,
                                 const Eigen::MatrixXd& covariance, int directions) {
  const int n = static_cast<int>(theta.size());
  const Eigen::Matrix3d S = SoftIronFromParameters(model, theta.data() + 3);
  DirectionDifference result;
  double sum_squares = 0.0;
  for (const Eigen::Vector3d& u : FibonacciSphere(directions)) {
    const Eigen::Vector3d m = theta.head<3>() + S.inverse() * (radius * u);
    Eigen::MatrixXd J(3, n);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-3;
      Eigen::VectorXd plus = theta, minus = theta;
      plus[j] += h;
      minus[j] -= h;
      J.col(j) = (Calibrated(model, plus, m) - Calibrated(model, minus, m)) / (2 * h);
    }
    const Eigen::Matrix3d A = J * covariance * J.transpose();
    const double angle = std::sqrt(std::max(0.0, A.trace() - u.dot(A * u))) / radius * 180.0 / M_PI;
    result.max_deg = std::max(result.max_deg, angle);
    sum_squares += angle * angle;
  }
  result.rms_deg = std::sqrt(sum_squares / directions);
  return result;
}

TEST(DirectionUncertaintyTest, IsTheProjectedCovarianceOfEachDirectionForEveryModel) {
  std::mt19937 random(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (EllipsoidModel model :
       {EllipsoidModel::kSphere, EllipsoidModel::kDiagonal, EllipsoidModel::kFull}) {
    const int n = ParameterCount(model);
    for (int trial = 0; trial < 10; ++trial) {
      // A soft iron near I (a fit's, at the min/max radius) with an offset of tens of µT.
      const Eigen::Matrix3d skew =
          Eigen::Matrix3d::NullaryExpr([&] { return 0.2 * normal(random); });
      const Eigen::Matrix3d S_full = Eigen::Matrix3d::Identity() + 0.5 * (skew + skew.transpose());
      Eigen::VectorXd theta(n);
      for (int i = 0; i < 3; ++i) theta[i] = 30.0 * normal(random);
      theta.tail(n - 3) = SoftIronToParameters(model, S_full);
      // A covariance with correlations: B·Bᵀ of a random B, at the scale of a fit's.
      const Eigen::MatrixXd B = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return normal(random); });
      const Eigen::MatrixXd covariance = 1e-4 * B * B.transpose();
      const double radius = 48.0;
      const DirectionDifference fast = DirectionUncertainty(model, theta, radius, covariance);
      const DirectionDifference slow = ByDefinition(model, theta, radius, covariance, 500);
      // Both are the same arithmetic up to rounding: relative agreement far below any digit
      // that is printed (two), limited by the differences' 1e-3 steps over unit entries.
      EXPECT_NEAR(fast.max_deg, slow.max_deg, 1e-8 * slow.max_deg) << EllipsoidModelName(model);
      EXPECT_NEAR(fast.rms_deg, slow.rms_deg, 1e-8 * slow.rms_deg) << EllipsoidModelName(model);
      EXPECT_GT(slow.rms_deg, 0.0);
    }
  }
}

}  // namespace
}  // namespace ironfit
