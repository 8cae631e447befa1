#include "solver/ellipsoid_cost.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

namespace ironfit {
namespace {

struct Point {
  Eigen::Vector3d m;
  double offset[3];
  double soft_iron[6];
};

// A random sample and parameters near a realistic calibration (S far from a rotation).
Point RandomPoint(EllipsoidModel model, std::mt19937* random) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Point p;
  p.m = Eigen::Vector3d(40 + 30 * u(*random), -20 + 30 * u(*random), 10 + 30 * u(*random));
  for (double& b : p.offset) b = 5 * u(*random);
  const double full[6] = {1.2 + 0.1 * u(*random), 0.1 * u(*random), 0.1 * u(*random),
                          0.8 + 0.1 * u(*random), 0.1 * u(*random), 1.0 + 0.1 * u(*random)};
  const double diagonal[3] = {full[0], full[3], full[5]};
  const double* source = model == EllipsoidModel::kFull       ? full
                         : model == EllipsoidModel::kDiagonal ? diagonal
                                                              : full;
  for (int j = 0; j < SoftIronParameterCount(model); ++j) p.soft_iron[j] = source[j];
  return p;
}

template <int K>
void CheckAgainstAutoDiff(EllipsoidModel model, ResidualSpace space) {
  std::mt19937 random(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Point p = RandomPoint(model, &random);
    const double radius = 47.0;
    ceres::AutoDiffCostFunction<EllipsoidResidual, 1, 3, K> automatic(
        new EllipsoidResidual(p.m, radius, model, space));
    double automatic_residual;
    double d_offset[3];
    double d_soft_iron[K];
    const double* parameters[2] = {p.offset, p.soft_iron};
    double* jacobians[2] = {d_offset, d_soft_iron};
    ASSERT_TRUE(automatic.Evaluate(parameters, &automatic_residual, jacobians));

    double residual;
    double jacobian[9];
    ASSERT_TRUE(EvaluateEllipsoidResidual(p.m, radius, model, space, p.offset, p.soft_iron,
                                          &residual, jacobian));
    EXPECT_NEAR(residual, automatic_residual, 1e-12 * (1 + std::abs(residual)));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(jacobian[i], d_offset[i], 1e-10) << "offset " << i;
    for (int j = 0; j < K; ++j) {
      EXPECT_NEAR(jacobian[3 + j], d_soft_iron[j], 1e-9 * (1 + std::abs(d_soft_iron[j])))
          << "soft iron " << j;
    }
  }
}

TEST(EllipsoidCostTest, AnalyticJacobianMatchesAutomaticDifferentiation) {
  for (ResidualSpace space : {ResidualSpace::kCalibrated, ResidualSpace::kMeasurement}) {
    CheckAgainstAutoDiff<1>(EllipsoidModel::kSphere, space);
    CheckAgainstAutoDiff<3>(EllipsoidModel::kDiagonal, space);
    CheckAgainstAutoDiff<6>(EllipsoidModel::kFull, space);
  }
}

// The measurement-space residual is, to first order, the distance from m to the ellipsoid.
TEST(EllipsoidCostTest, MeasurementResidualIsTheDistanceToTheEllipsoid) {
  const double s[6] = {1.5, 0.0, 0.0, 0.7, 0.0, 1.0};
  const double offset[3] = {3, -2, 1};
  // On the x axis of the ellipsoid |S(m − b)| = 50, the surface is at 50/1.5 from b.
  const Eigen::Vector3d m(3 + 50 / 1.5 + 0.01, -2, 1);
  double r;
  ASSERT_TRUE(EvaluateEllipsoidResidual(m, 50, EllipsoidModel::kFull, ResidualSpace::kMeasurement,
                                        offset, s, &r, nullptr));
  EXPECT_NEAR(r, 0.01, 1e-12);
  ASSERT_TRUE(EvaluateEllipsoidResidual(m, 50, EllipsoidModel::kFull, ResidualSpace::kCalibrated,
                                        offset, s, &r, nullptr));
  EXPECT_NEAR(r, 0.015, 1e-12);  // Scaled by the axis' 1.5.
}

// The compressed block gives Ceres the per-sample problem's cost, gradient and Gauss–Newton
// matrix exactly, with and without a robust loss.
TEST(EllipsoidCostTest, BlockCompressionIsExact) {
  std::mt19937 random(11);
  const EllipsoidModel model = EllipsoidModel::kFull;
  const Point p = RandomPoint(model, &random);
  std::vector<Eigen::Vector3d> samples;
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    samples.push_back(p.m + Eigen::Vector3d(gauss(random), gauss(random), gauss(random)) * 20.0);
  }
  ceres::CauchyLoss cauchy(0.8);
  for (const ceres::LossFunction* loss : {static_cast<const ceres::LossFunction*>(nullptr),
                                          static_cast<const ceres::LossFunction*>(&cauchy)}) {
    const double radius = 45.0;
    EllipsoidBlockCost block(samples.data(), samples.size(), radius, model,
                             ResidualSpace::kMeasurement, loss);
    ASSERT_EQ(block.num_residuals(), 10);
    double residuals[10];
    double jacobian_offset[30];
    double jacobian_soft_iron[60];
    const double* parameters[2] = {p.offset, p.soft_iron};
    double* jacobians[2] = {jacobian_offset, jacobian_soft_iron};
    ASSERT_TRUE(block.Evaluate(parameters, residuals, jacobians));
    Eigen::Matrix<double, 10, 9> J;
    for (int r = 0; r < 10; ++r) {
      for (int c = 0; c < 3; ++c) J(r, c) = jacobian_offset[r * 3 + c];
      for (int c = 0; c < 6; ++c) J(r, 3 + c) = jacobian_soft_iron[r * 6 + c];
    }
    const Eigen::Map<const Eigen::Matrix<double, 10, 1>> f(residuals);

    // The same from one residual at a time, with Ceres' own corrector for ρ'' ≤ 0.
    Eigen::Matrix<double, 9, 9> H = Eigen::Matrix<double, 9, 9>::Zero();
    Eigen::Matrix<double, 9, 1> g = Eigen::Matrix<double, 9, 1>::Zero();
    double cost = 0.0;
    for (const Eigen::Vector3d& m : samples) {
      double r;
      Eigen::Matrix<double, 9, 1> j;
      ASSERT_TRUE(EvaluateEllipsoidResidual(m, radius, model, ResidualSpace::kMeasurement, p.offset,
                                            p.soft_iron, &r, j.data()));
      double rho[3] = {r * r, 1.0, 0.0};
      if (loss != nullptr) loss->Evaluate(r * r, rho);
      cost += rho[0];
      H += rho[1] * j * j.transpose();
      g += rho[1] * r * j;
    }
    EXPECT_NEAR(f.squaredNorm(), cost, 1e-9 * cost);
    EXPECT_TRUE((J.transpose() * J).isApprox(H, 1e-10));
    EXPECT_TRUE((J.transpose() * f).isApprox(g, 1e-9));

    // Without Jacobians only the cost is needed, and it is the same.
    double cost_only[10];
    ASSERT_TRUE(block.Evaluate(parameters, cost_only, nullptr));
    const double cost_only_sum = Eigen::Map<Eigen::Matrix<double, 10, 1>>(cost_only).squaredNorm();
    EXPECT_NEAR(cost_only_sum, cost, 1e-9 * cost);
  }
}

TEST(EllipsoidCostTest, SampleAtTheCentreIsUndefined) {
  const double s[1] = {1.0};
  const double offset[3] = {1, 2, 3};
  double r;
  EXPECT_FALSE(EvaluateEllipsoidResidual(Eigen::Vector3d(1, 2, 3), 10, EllipsoidModel::kSphere,
                                         ResidualSpace::kMeasurement, offset, s, &r, nullptr));
}

}  // namespace
}  // namespace ironfit
