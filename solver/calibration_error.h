// How far a calibration is from the truth of a synthetic data set.
#ifndef IRONFIT_SOLVER_CALIBRATION_ERROR_H_
#define IRONFIT_SOLVER_CALIBRATION_ERROR_H_

#include <Eigen/Core>

#include "solver/calibration.h"
#include "solver/sphere_directions.h"

namespace ironfit {

struct CalibrationError {
  Eigen::Vector3d offset_error_ut = Eigen::Vector3d::Zero();  // estimate − truth
  // ‖Ŝ − Ŝ_truth‖_F / ‖Ŝ_truth‖_F with Ŝ = S / det(S)^(1/3): the shape, whatever the radius
  // convention.
  double shape_error = 0.0;
  DirectionDifference direction;  // Over the truth's sphere.
};

// The soft iron scaled to det = 1.
Eigen::Matrix3d ShapeOf(const Eigen::Matrix3d& soft_iron);

CalibrationError CompareToTruth(const Calibration& truth, const Calibration& estimate);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_CALIBRATION_ERROR_H_
