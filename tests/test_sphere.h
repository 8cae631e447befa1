// Points of known truth for tests: near-uniform directions on the unit sphere, and a
// calibration's inverse to distort them as a magnetometer would.
#ifndef IRONFIT_TESTS_TEST_SPHERE_H_
#define IRONFIT_TESTS_TEST_SPHERE_H_

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "solver/calibration.h"

namespace ironfit {

// A Fibonacci lattice: n directions spread evenly over the sphere.
inline std::vector<Eigen::Vector3d> FibonacciSphere(int n) {
  std::vector<Eigen::Vector3d> points;
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    points.emplace_back(r * std::cos(golden_angle * i), r * std::sin(golden_angle * i), z);
  }
  return points;
}

// The measurements that `truth` calibrates onto its reference sphere.
inline std::vector<Eigen::Vector3d> Distort(const std::vector<Eigen::Vector3d>& directions,
                                            const Calibration& truth) {
  std::vector<Eigen::Vector3d> samples;
  for (const Eigen::Vector3d& u : directions) samples.push_back(truth.Unapply(truth.radius_ut * u));
  return samples;
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_TEST_SPHERE_H_
