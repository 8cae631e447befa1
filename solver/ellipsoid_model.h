// The ellipsoid models ironfit fits, and how their parameters make the soft-iron matrix S.
//
//   sphere    S = s·I                          1 parameter
//   diagonal  S = diag(s0, s1, s2)             3 parameters (what min/max assumes)
//   full      S = [s0 s1 s2; s1 s3 s4; s2 s4 s5]  6 parameters, symmetric
//
// S depends linearly on its parameters, S = Σ_j s_j·E_j, which keeps the Jacobian simple.
// Together with the hard-iron offset b (3 parameters) a model has 4, 6 or 9 parameters.
#ifndef IRONFIT_SOLVER_ELLIPSOID_MODEL_H_
#define IRONFIT_SOLVER_ELLIPSOID_MODEL_H_

#include <Eigen/Core>
#include <string>

namespace ironfit {

enum class EllipsoidModel { kSphere, kDiagonal, kFull };

// "sphere", "diagonal", "full".
std::string EllipsoidModelName(EllipsoidModel model);
bool ParseEllipsoidModel(const std::string& name, EllipsoidModel* model);

// Number of soft-iron parameters: 1, 3 or 6.
int SoftIronParameterCount(EllipsoidModel model);
// Offset and soft iron together: 4, 6 or 9.
inline int ParameterCount(EllipsoidModel model) { return 3 + SoftIronParameterCount(model); }

// The basis matrix E_j: S = Σ_j s_j·E_j.
Eigen::Matrix3d SoftIronBasis(EllipsoidModel model, int j);

template <typename T>
Eigen::Matrix<T, 3, 3> SoftIronFromParameters(EllipsoidModel model, const T* s) {
  Eigen::Matrix<T, 3, 3> S = Eigen::Matrix<T, 3, 3>::Zero();
  switch (model) {
    case EllipsoidModel::kSphere:
      S(0, 0) = S(1, 1) = S(2, 2) = s[0];
      break;
    case EllipsoidModel::kDiagonal:
      S(0, 0) = s[0];
      S(1, 1) = s[1];
      S(2, 2) = s[2];
      break;
    case EllipsoidModel::kFull:
      S << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
      break;
  }
  return S;
}

// The model's parameters closest to a symmetric matrix: its diagonal mean, its diagonal, or its
// upper triangle.
Eigen::VectorXd SoftIronToParameters(EllipsoidModel model, const Eigen::Matrix3d& S);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_ELLIPSOID_MODEL_H_
