// The classic min/max method (docs/method.md), per axis i, exactly as it is written:
//
//   offset[i] = (max[i] + min[i]) / 2          hard iron: centre of the axis' range
//   scale[i]  = (max[i] − min[i]) / 2          half range ("raggio x")
//   average   = (scale[0] + scale[1] + scale[2]) / 3       ("raggio medio")
//   calibrated[i] = (m[i] − offset[i]) / scale[i] · average
//
// As a Calibration: soft_iron = diag(average / scale), radius = average. It assumes the
// ellipsoid's axes are the sensor's axes and that the extremes were sampled; one spike moves
// it, which is why ironfit also fits the full model.
#ifndef IRONFIT_SOLVER_MINMAX_H_
#define IRONFIT_SOLVER_MINMAX_H_

#include <Eigen/Core>
#include <vector>

#include "common/status.h"
#include "solver/calibration.h"

namespace ironfit {

struct MinMaxCalibration {
  double average_ut = 1.0;  // The radius of the reference sphere.
  Eigen::Vector3d offset_ut = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale_ut = Eigen::Vector3d::Ones();
  // The per-axis extremes of the samples that offset and scale come from.
  Eigen::Vector3d min_ut = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_ut = Eigen::Vector3d::Zero();

  // (m − offset) / scale · average, in the classic method's order of operations.
  Eigen::Vector3d Apply(const Eigen::Vector3d& m_ut) const {
    return (m_ut - offset_ut).cwiseQuotient(scale_ut) * average_ut;
  }
  Calibration AsCalibration() const;
};

// Fails (kUndetermined) on no samples or an axis without spread, where scale would be 0.
Status ComputeMinMax(const std::vector<Eigen::Vector3d>& samples_ut, MinMaxCalibration* result);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_MINMAX_H_
