// The one positive-definite square root of the program, for soft-iron matrices.
//
// A symmetric S and its positive-definite form √(S²) = V·|Λ|·Vᵀ (S = V·Λ·Vᵀ) differ by an
// orthogonal P that commutes with S, so |S·P·d| = |S·d| for every d: both residuals of the fit
// (docs/method.md), |S(m − b)| − R and its measurement-space form divided by |S·u|, are the
// same under either, and so is the outlier rule written to the calibration file
// (docs/calibration-format.md, which admits positive-definite soft irons only, as `ironfit
// apply` does). Levenberg–Marquardt can leave S with a negative eigenvalue; the fit and the
// file writer both turn it into this form.
#ifndef IRONFIT_SOLVER_POSITIVE_DEFINITE_H_
#define IRONFIT_SOLVER_POSITIVE_DEFINITE_H_

#include <Eigen/Core>

namespace ironfit {

// Whether the symmetric S is finite and has only positive eigenvalues.
bool IsPositiveDefinite(const Eigen::Matrix3d& S);

// √(S²) for a symmetric S, symmetric to the last bit (the file's reader checks symmetry); S
// itself when it is positive definite already, or when its eigenvalues cannot be computed.
Eigen::Matrix3d PositiveDefiniteForm(const Eigen::Matrix3d& S);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_POSITIVE_DEFINITE_H_
