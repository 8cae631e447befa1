// Points of known truth for tests: a calibration's inverse distorts directions as a
// magnetometer would.
#ifndef IRONFIT_TESTS_TEST_SPHERE_H_
#define IRONFIT_TESTS_TEST_SPHERE_H_

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "solver/calibration.h"
#include "solver/sphere_directions.h"
#include "solver/synthetic.h"

namespace ironfit {

// A truth of axis-aligned soft iron: offset, the diagonal of S, and the reference radius.
inline Calibration DiagonalTruth(const Eigen::Vector3d& offset_ut, const Eigen::Vector3d& axes,
                                 double radius_ut) {
  Calibration truth;
  truth.offset_ut = offset_ut;
  truth.soft_iron = axes.asDiagonal();
  truth.radius_ut = radius_ut;
  return truth;
}

// The measurements that `truth` calibrates onto its reference sphere.
inline std::vector<Eigen::Vector3d> Distort(const std::vector<Eigen::Vector3d>& directions,
                                            const Calibration& truth) {
  std::vector<Eigen::Vector3d> samples;
  for (const Eigen::Vector3d& u : directions) samples.push_back(truth.Unapply(truth.radius_ut * u));
  return samples;
}

// The standard case: axis ratios up to 1.1/0.92 under the given rotation, offsets of
// tens of µT, 0.3 µT of noise on a 48 µT field.
inline SyntheticOptions StandardSynthetic(int samples, const Eigen::Vector3d& rotation_deg,
                                          uint64_t seed) {
  SyntheticOptions o;
  o.samples = samples;
  o.field_ut = 48.0;
  o.noise_ut = 0.3;
  o.offset_ut = Eigen::Vector3d(25.0, -40.0, 12.0);
  o.distortion = DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), rotation_deg);
  o.seed = seed;
  return o;
}

}  // namespace ironfit

#endif  // IRONFIT_TESTS_TEST_SPHERE_H_
