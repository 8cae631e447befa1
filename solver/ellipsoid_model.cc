#include "solver/ellipsoid_model.h"

#include <glog/logging.h>

#include "solver/enum_names.h"

namespace ironfit {

namespace {

// The default first: the name of a value outside the table.
constexpr EnumName<EllipsoidModel> kEllipsoidModelNames[] = {
    {EllipsoidModel::kFull, "full"},
    {EllipsoidModel::kSphere, "sphere"},
    {EllipsoidModel::kDiagonal, "diagonal"}};

}  // namespace

std::string EllipsoidModelName(EllipsoidModel model) { return NameOf(kEllipsoidModelNames, model); }

bool ParseEllipsoidModel(const std::string& name, EllipsoidModel* model) {
  return ValueOf(kEllipsoidModelNames, name, model);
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
