// Synthetic distorted spheres with known truth, for tests and `ironfit synth`.
//
// A true field B of magnitude field_ut and direction u is measured as
//   m = A·B + b + noise
// with A the distortion (soft iron, scale and misalignment; any invertible matrix, symmetric or
// not) and b the hard-iron offset. The truth calibration is the symmetric S = (A·Aᵀ)^(-1/2)
// with radius field_ut: |S·(m − b)| = |B| for every noise-free sample, as
// docs/calibration-format.md defines a calibration.
#ifndef IRONFIT_SOLVER_SYNTHETIC_H_
#define IRONFIT_SOLVER_SYNTHETIC_H_

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "solver/calibration.h"

namespace ironfit {

// Which true field directions the device was turned through.
enum class Coverage {
  kFull,        // the whole sphere
  kHemisphere,  // u_z ≥ 0
  kBand,        // |latitude| ≤ band_deg about the z axis' equator
  kCap,         // within cap_deg of +z
  kPlane,       // u_z = 0: one great circle, a device turned about z only
};
std::string CoverageName(Coverage coverage);
bool ParseCoverage(const std::string& name, Coverage* coverage);

struct SyntheticOptions {
  int samples = 5000;
  double field_ut = 48.0;
  Eigen::Vector3d offset_ut = Eigen::Vector3d(25.0, -40.0, 12.0);
  Eigen::Matrix3d distortion = Eigen::Matrix3d::Identity();  // A
  double noise_ut = 0.3;  // Standard deviation per axis, measurement space.
  Coverage coverage = Coverage::kFull;
  double band_deg = 35.0;
  double cap_deg = 30.0;
  double outlier_fraction = 0.0;  // Share of samples with a spike added.
  double outlier_min_ut = 10.0;   // Spike magnitude, uniform in [min, max], random direction.
  double outlier_max_ut = 50.0;
  uint64_t seed = 1;

  Status Check() const;
};

struct SyntheticSamples {
  std::vector<Eigen::Vector3d> field_ut;
  std::vector<uint8_t> outlier;  // 1 where a spike was added.
  std::size_t outliers = 0;
  Calibration truth;
};

SyntheticSamples MakeSyntheticSamples(const SyntheticOptions& options);

// A symmetric distortion with principal scales `scales`, rotated by Euler angles (degrees,
// about x, then y, then z): R·diag(scales)·Rᵀ.
Eigen::Matrix3d DistortionFromAxes(const Eigen::Vector3d& scales,
                                   const Eigen::Vector3d& rotation_deg);

// The symmetric soft iron that undoes distortion A: (A·Aᵀ)^(-1/2).
Eigen::Matrix3d SoftIronUndoing(const Eigen::Matrix3d& distortion);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_SYNTHETIC_H_
