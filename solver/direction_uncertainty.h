// How well a fit's covariance pins down the directions it calibrates.
#ifndef IRONFIT_SOLVER_DIRECTION_UNCERTAINTY_H_
#define IRONFIT_SOLVER_DIRECTION_UNCERTAINTY_H_

#include <Eigen/Core>

#include "solver/ellipsoid_model.h"
#include "solver/sphere_directions.h"

namespace ironfit {

// 1σ direction uncertainty over the sphere, in degrees: for each calibrated direction u of a
// Fibonacci lattice of `directions`, the covariance of c = S·(m − b) at m = b + radius·S⁻¹·u,
// projected perpendicular to u, as an angle:
//
//   A(u) = J·C·Jᵀ,  J = ∂c/∂θ = [−S | E_1·d … E_k·d],  d = radius·S⁻¹·u,
//   angle(u) = √(tr A − uᵀ·A·u) / radius   (tr(P·A·P) with P = I − u·uᵀ, a projection).
//
// theta holds the model's parameters (offset, soft iron), covariance their n × n covariance.
DirectionDifference DirectionUncertainty(EllipsoidModel model, const Eigen::VectorXd& theta,
                                         double radius, const Eigen::MatrixXd& covariance,
                                         int directions = 500);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_DIRECTION_UNCERTAINTY_H_
