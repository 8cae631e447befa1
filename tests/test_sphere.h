// Points of known truth for tests: a calibration's inverse distorts directions as a
// magnetometer would.
#ifndef IRONFIT_TESTS_TEST_SPHERE_H_
#define IRONFIT_TESTS_TEST_SPHERE_H_

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "solver/calibration.h"
#include "solver/sphere_directions.h"

namespace ironfit {

// The measurements that `truth` calibrates onto its reference sphere.
inline std::vector<Eigen::Vector3d> Distort(const std::vector<Eigen::Vector3d>& directions,
                                            const Calibration& truth) {
  std::vector<Eigen::Vector3d> samples;
  for (const Eigen::Vector3d& u : directions) samples.push_back(truth.Unapply(truth.radius_ut * u));
  return samples;
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_TEST_SPHERE_H_
