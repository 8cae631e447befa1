#include "solver/calibration_error.h"

#include <Eigen/LU>
#include <cmath>

namespace ironfit {

Eigen::Matrix3d ShapeOf(const Eigen::Matrix3d& soft_iron) {
  return soft_iron / std::cbrt(soft_iron.determinant());
}

CalibrationError CompareToTruth(const Calibration& truth, const Calibration& estimate) {
  CalibrationError error;
  error.offset_error_ut = estimate.offset_ut - truth.offset_ut;
  const Eigen::Matrix3d true_shape = ShapeOf(truth.soft_iron);
  error.shape_error = (ShapeOf(estimate.soft_iron) - true_shape).norm() / true_shape.norm();
  error.direction = CompareDirections(truth, estimate);
  return error;
}

}  // namespace ironfit
