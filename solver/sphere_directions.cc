#include "solver/sphere_directions.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

namespace ironfit {

namespace {

std::vector<Eigen::Vector3d> MakeFibonacciSphere(int n) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(n);
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    points.emplace_back(r * std::cos(golden_angle * i), r * std::sin(golden_angle * i), z);
  }
  return points;
}

}  // namespace

const std::vector<Eigen::Vector3d>& FibonacciSphere(int n) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<const std::vector<Eigen::Vector3d>>> lattices;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<const std::vector<Eigen::Vector3d>>& lattice = lattices[n];
  if (!lattice)
    lattice = std::make_unique<const std::vector<Eigen::Vector3d>>(MakeFibonacciSphere(n));
  return *lattice;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of cross and dot keeps precision for tiny angles, where acos of the dot loses it.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

DirectionDifference CompareDirections(const Calibration& reference, const Calibration& other,
                                      int directions) {
  DirectionDifference difference;
  double sum_squares = 0.0;
  const Eigen::Matrix3d inverse = reference.soft_iron.inverse();
  for (const Eigen::Vector3d& u : FibonacciSphere(directions)) {
    const Eigen::Vector3d m = inverse * (reference.radius_ut * u) + reference.offset_ut;
    const double angle = AngleDeg(u, other.Apply(m));
    difference.max_deg = std::max(difference.max_deg, angle);
    sum_squares += angle * angle;
  }
  difference.rms_deg = std::sqrt(sum_squares / directions);
  return difference;
}

}  // namespace ironfit
