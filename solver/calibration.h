// A magnetometer calibration in the convention of docs/calibration-format.md:
//
//   calibrated_ut = soft_iron · (m_ut − offset_ut),   |calibrated_ut| ≈ radius_ut
//
// soft_iron is symmetric positive definite; offset_ut is the hard-iron vector. Every method
// (min/max, the full fit) produces one, so residuals and comparisons treat them alike.
#ifndef IRONFIT_SOLVER_CALIBRATION_H_
#define IRONFIT_SOLVER_CALIBRATION_H_

#include <Eigen/Core>
#include <Eigen/LU>

namespace ironfit {

struct Calibration {
  Eigen::Vector3d offset_ut = Eigen::Vector3d::Zero();
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
  double radius_ut = 0.0;

  Eigen::Vector3d Apply(const Eigen::Vector3d& m_ut) const {
    return soft_iron * (m_ut - offset_ut);
  }
  // The measurement that calibrates to calibrated_ut: soft_iron⁻¹ · calibrated_ut + offset_ut.
  Eigen::Vector3d Unapply(const Eigen::Vector3d& calibrated_ut) const {
    return soft_iron.inverse() * calibrated_ut + offset_ut;
  }
};

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_CALIBRATION_H_
