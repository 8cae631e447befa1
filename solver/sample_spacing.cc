#include "solver/sample_spacing.h"

#include <algorithm>
#include <cmath>

namespace ironfit {

namespace {

// Cube indices stay within ±2^20 (at 2 µT, ±2 T): far beyond any magnetometer, and three fit
// in one 64-bit key.
constexpr int64_t kCubeRange = int64_t{1} << 20;

int64_t CubeIndex(double field_ut, double spacing_ut) {
  const double index = std::floor(field_ut / spacing_ut);
  return static_cast<int64_t>(std::clamp(index, -kCubeRange + 2.0, kCubeRange - 2.0));
}

}  // namespace

int64_t SampleSpacing::CubeKey(const Eigen::Vector3d& field_ut, int dx, int dy, int dz) const {
  const int64_t x = CubeIndex(field_ut.x(), spacing_ut_) + dx + kCubeRange;
  const int64_t y = CubeIndex(field_ut.y(), spacing_ut_) + dy + kCubeRange;
  const int64_t z = CubeIndex(field_ut.z(), spacing_ut_) + dz + kCubeRange;
  return (x << 42) | (y << 21) | z;
}

bool SampleSpacing::Keep(const Eigen::Vector3d& field_ut) {
  if (!field_ut.allFinite()) return false;
  if (spacing_ut_ <= 0.0) {
    kept_ut_.push_back(field_ut);
    return true;
  }
  const double spacing_squared = spacing_ut_ * spacing_ut_;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const auto cube = cubes_.find(CubeKey(field_ut, dx, dy, dz));
        if (cube == cubes_.end()) continue;
        for (const uint32_t k : cube->second) {
          if ((kept_ut_[k] - field_ut).squaredNorm() <= spacing_squared) return false;
        }
      }
    }
  }
  cubes_[CubeKey(field_ut, 0, 0, 0)].push_back(static_cast<uint32_t>(kept_ut_.size()));
  kept_ut_.push_back(field_ut);
  return true;
}

}  // namespace ironfit
