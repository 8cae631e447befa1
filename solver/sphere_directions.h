// Directions over the whole sphere, and how far apart two calibrations point over them.
#ifndef IRONFIT_SOLVER_SPHERE_DIRECTIONS_H_
#define IRONFIT_SOLVER_SPHERE_DIRECTIONS_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "solver/calibration.h"

namespace ironfit {

// n unit vectors spread evenly over the sphere (a Fibonacci lattice): deterministic, and each
// covers about the same area, so a mean over them is a mean over the sphere. Made once per n
// and kept for the process (every fit asks for the same few lattices, and making one of 2,000
// points cost as much as the comparison over it); safe from any thread.
const std::vector<Eigen::Vector3d>& FibonacciSphere(int n);
// The same lattice, also as separate coordinate arrays for loops that vectorise.
struct SphereLattice {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> x, y, z;
};
const SphereLattice& FibonacciLattice(int n);

// Angle in degrees between two vectors.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
// The same from the norm of their cross product and their dot product: atan2(sine, cosine).
double AngleDegOfParts(double sine, double cosine);
// atan(x) for x ≥ 0 (+∞ included), branch-free so that loops of it vectorise; within a few
// units in the last place of std::atan (tests/sphere_directions_test.cc).
double AtanOfNonNegative(double x);

struct DirectionDifference {
  double max_deg = 0.0;
  double rms_deg = 0.0;
};

// For each direction u of the reference's calibrated sphere, the measurement m that reference
// maps to radius·u; the angle between u and other.Apply(m). Over a Fibonacci lattice.
DirectionDifference CompareDirections(const Calibration& reference, const Calibration& other,
                                      int directions = 2000);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_SPHERE_DIRECTIONS_H_
