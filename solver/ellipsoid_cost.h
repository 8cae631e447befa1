// The residual ironfit minimises, and the Ceres cost function that evaluates it in batches.
//
// For a sample m (µT), offset b and soft iron S, with d = m − b and v = S·d:
//
//   plain:              r = |v| − R                      (µT of calibrated field)
//   measurement space:  r = (|v| − R) / |S·u|,  u = v/|v|  (µT of measured field)
//
// The second divides by the norm of the plain residual's gradient with respect to m, so that
// to first order it is the distance from m to the ellipsoid. Sensor noise is isotropic in
// measurement space, so this is the residual whose least squares is maximum likelihood when S
// is far from a rotation; for S = s·I the two differ only by the constant s.
#ifndef IRONFIT_SOLVER_ELLIPSOID_COST_H_
#define IRONFIT_SOLVER_ELLIPSOID_COST_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>

#include "solver/chunk_loss.h"
#include "solver/ellipsoid_model.h"

namespace ironfit {

enum class ResidualSpace { kCalibrated, kMeasurement };

// One sample's residual, templated so that automatic differentiation can check the analytic
// Jacobian below (tests/ellipsoid_cost_test.cc). offset: 3 values; soft_iron: the model's.
struct EllipsoidResidual {
  EllipsoidResidual(const Eigen::Vector3d& m_ut, double radius_ut, EllipsoidModel model,
                    ResidualSpace space)
      : m_ut(m_ut), radius_ut(radius_ut), model(model), space(space) {}

  template <typename T>
  bool operator()(const T* offset, const T* soft_iron, T* residual) const {
    using Vector3T = Eigen::Matrix<T, 3, 1>;
    const Eigen::Matrix<T, 3, 3> S = SoftIronFromParameters(model, soft_iron);
    const Vector3T d = m_ut.cast<T>() - Vector3T(offset[0], offset[1], offset[2]);
    const Vector3T v = S * d;
    const T n = v.norm();
    residual[0] = n - T(radius_ut);
    if (space == ResidualSpace::kMeasurement) residual[0] /= (S * (v / n)).norm();
    return true;
  }

  Eigen::Vector3d m_ut;
  double radius_ut;
  EllipsoidModel model;
  ResidualSpace space;
};

// The analytic residual of one sample and, if jacobian is not null, its derivatives with
// respect to [offset (3), soft-iron parameters] (ParameterCount(model) values). False where
// the residual is undefined (m = b, or S·d = 0).
bool EvaluateEllipsoidResidual(const Eigen::Vector3d& m_ut, double radius_ut, EllipsoidModel model,
                               ResidualSpace space, const double* offset, const double* soft_iron,
                               double* residual, double* jacobian);

// Residuals of n samples at once (vectorised); NaN where undefined.
void EvaluateEllipsoidResiduals(const Eigen::Vector3d* samples_ut, std::size_t n, double radius_ut,
                                EllipsoidModel model, ResidualSpace space, const double* offset,
                                const double* soft_iron, double* residuals);

// A Ceres cost function for a block of samples, with a robust loss applied per sample.
//
// Why not one residual block per sample: with a million samples, Ceres' per-block bookkeeping
// and its million-row Jacobian cost far more than the arithmetic. Why not a block returning
// all its samples' residuals: the same million-row Jacobian. Instead each block returns the
// exact QR-style compression of its samples' least-squares problem: with H = Σ JᵢᵀJᵢ = UᵀU and
// g = Σ Jᵢᵀrᵢ, it returns residuals [U⁻ᵀg; t] with Jacobian [U; 0] and t² = C − |U⁻ᵀg|², where
// C = Σ rᵢ². Cost, gradient and Gauss–Newton matrix are then exactly those of the per-sample
// problem, which is all Levenberg–Marquardt and the covariance use, at p+1 rows a block.
//
// The robust loss ρ is applied per sample as Ceres' own Corrector does for losses with
// ρ'' ≤ 0 (Cauchy everywhere, Huber everywhere): rᵢ and Jᵢ are scaled by √ρ'(rᵢ²), and C is
// Σ ρ(rᵢ²). That keeps t² ≥ 0, since ρ(s) ≥ ρ'(s)·s for both losses.
class EllipsoidBlockCost : public ceres::CostFunction {
 public:
  // samples must outlive the cost function; loss is not owned and may be null. excluded, if
  // not null, has one flag per sample: samples flagged 1 (outliers) are left out, which spares
  // a copy of all the others.
  EllipsoidBlockCost(const Eigen::Vector3d* samples_ut, std::size_t count, double radius_ut,
                     EllipsoidModel model, ResidualSpace space, const ceres::LossFunction* loss,
                     const uint8_t* excluded = nullptr);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  // The compressed residuals and both Jacobian blocks (row-major), computed afresh.
  bool EvaluateCompressed(double const* const* parameters, double* residuals,
                          double* jacobian_offset, double* jacobian_soft_iron) const;

  const Eigen::Vector3d* samples_ut_;
  std::size_t count_;
  double radius_ut_;
  EllipsoidModel model_;
  ResidualSpace space_;
  const ChunkLoss* loss_;               // Null without a loss.
  std::unique_ptr<ChunkLoss> adapter_;  // For a loss that is not a ChunkLoss.
  const uint8_t* excluded_;

  // The last evaluation with Jacobians. Ceres evaluates the Jacobian at the solution once when
  // the minimiser accepts its last step, and the solve again for JᵀJ and the covariance
  // (Problem::Evaluate in ellipsoid_solve.cc); over a million samples the second pass would
  // cost as much as the first, for the same numbers.
  mutable std::mutex cache_mutex_;
  mutable bool cache_valid_ = false;
  mutable double cache_parameters_[9];
  mutable double cache_residuals_[10];
  mutable double cache_jacobians_[2][60];
};

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_ELLIPSOID_COST_H_
