#include "solver/ellipsoid_model.h"

#include <glog/logging.h>

namespace ironfit {

std::string EllipsoidModelName(EllipsoidModel model) {
  switch (model) {
    case EllipsoidModel::kSphere:
      return "sphere";
    case EllipsoidModel::kDiagonal:
      return "diagonal";
    case EllipsoidModel::kFull:
      break;
  }
  return "full";
}

bool ParseEllipsoidModel(const std::string& name, EllipsoidModel* model) {
  for (EllipsoidModel m :
       {EllipsoidModel::kSphere, EllipsoidModel::kDiagonal, EllipsoidModel::kFull}) {
    if (name == EllipsoidModelName(m)) {
      *model = m;
      return true;
    }
  }
  return false;
}

int SoftIronParameterCount(EllipsoidModel model) {
  switch (model) {
    case EllipsoidModel::kSphere:
      return 1;
    case EllipsoidModel::kDiagonal:
      return 3;
    case EllipsoidModel::kFull:
      break;
  }
  return 6;
}

Eigen::Matrix3d SoftIronBasis(EllipsoidModel model, int j) {
  CHECK_GE(j, 0);
  CHECK_LT(j, SoftIronParameterCount(model));
  double s[6] = {0, 0, 0, 0, 0, 0};
  s[j] = 1.0;
  return SoftIronFromParameters(model, s);
}

Eigen::VectorXd SoftIronToParameters(EllipsoidModel model, const Eigen::Matrix3d& S) {
  Eigen::VectorXd s(SoftIronParameterCount(model));
  switch (model) {
    case EllipsoidModel::kSphere:
      s[0] = S.trace() / 3.0;
      break;
    case EllipsoidModel::kDiagonal:
      s = S.diagonal();
      break;
    case EllipsoidModel::kFull:
      s << S(0, 0), S(0, 1), S(0, 2), S(1, 1), S(1, 2), S(2, 2);
      break;
  }
  return s;
}

}  // namespace ironfit
