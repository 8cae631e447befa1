#include "solver/minmax.h"

#include <cmath>
#include <string>

namespace ironfit {

Calibration MinMaxCalibration::AsCalibration() const {
  Calibration calibration;
  calibration.offset_ut = offset_ut;
  calibration.soft_iron =
      (Eigen::Vector3d::Constant(average_ut).cwiseQuotient(scale_ut)).asDiagonal();
  calibration.radius_ut = average_ut;
  return calibration;
}

Status ComputeMinMax(const std::vector<Eigen::Vector3d>& samples_ut, MinMaxCalibration* result) {
  if (samples_ut.empty()) return Status::Undetermined("no usable samples for min/max");
  Eigen::Vector3d lo = samples_ut.front();
  Eigen::Vector3d hi = samples_ut.front();
  for (const Eigen::Vector3d& m : samples_ut) {
    lo = lo.cwiseMin(m);
    hi = hi.cwiseMax(m);
  }
  MinMaxCalibration minmax;
  minmax.min_ut = lo;
  minmax.max_ut = hi;
  minmax.offset_ut = (hi + lo) / 2.0;
  minmax.scale_ut = (hi - lo) / 2.0;
  minmax.average_ut = minmax.scale_ut.sum() / 3.0;
  // A spread below 1e-9 of the values is rounding noise, not a range the device was turned
  // through; dividing by it would print a confident nonsense.
  const double magnitude = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  static const char* const kAxis[] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    if (!(minmax.scale_ut[i] > 1e-9 * magnitude) || !(minmax.scale_ut[i] > 0.0)) {
      return Status::Undetermined(std::string("axis ") + kAxis[i] +
                                  " has no spread (every sample reads the same " + kAxis[i] +
                                  "): turn the device about the other axes");
    }
  }
  *result = minmax;
  return Status::Ok();
}

}  // namespace ironfit
