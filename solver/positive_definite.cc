#include "solver/positive_definite.h"

#include <Eigen/Eigenvalues>

namespace ironfit {

bool IsPositiveDefinite(const Eigen::Matrix3d& S) {
  // Eigen's minCoeff can pass over a NaN eigenvalue: a non-finite S is refused before.
  if (!S.allFinite()) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(S, Eigen::EigenvaluesOnly);
  return eigen.eigenvalues().minCoeff() > 0.0;
}

Eigen::Matrix3d PositiveDefiniteForm(const Eigen::Matrix3d& S) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(S);
  if (eigen.info() != Eigen::Success || eigen.eigenvalues().minCoeff() > 0.0) return S;
  const Eigen::Matrix3d root = eigen.eigenvectors() * eigen.eigenvalues().cwiseAbs().asDiagonal() *
                               eigen.eigenvectors().transpose();
  return 0.5 * (root + root.transpose());
}

}  // namespace ironfit
