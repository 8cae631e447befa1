// How much of the sphere of field directions the samples cover.
//
// The sphere is cut into 100 cells of equal area: 10 zones of equal height in z (equal height
// means equal area, Archimedes), each cut into 10 sectors of 36° of longitude. The coverage is
// the fraction of cells that hold at least one calibrated direction.
#ifndef IRONFIT_SOLVER_COVERAGE_H_
#define IRONFIT_SOLVER_COVERAGE_H_

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <string>
#include <vector>

namespace ironfit {

inline constexpr int kCoverageZones = 10;
inline constexpr int kCoverageSectors = 10;
inline constexpr int kCoverageCells = kCoverageZones * kCoverageSectors;

// The cell of a vector (x, y, z) of length norm > 0: zone · kCoverageSectors + sector, zone 0
// around −z. Inline and branch-free, so that loops over a million samples vectorise.
//
// The sector without atan2: in the half-plane y ≥ 0 (angles 0..π) the sector is the number of
// the boundaries at 36°, 72°, 108°, 144° that the direction is past, sin(φ − θ_k) ≥ 0, i.e.
// cos θ_k·y − sin θ_k·x ≥ 0; in y < 0 it is 5 plus the number of the opposite boundaries it is
// past, where the same expression is ≤ 0.
inline int CoverageCell(double x, double y, double z, double norm) {
  static_assert(kCoverageZones == 10 && kCoverageSectors == 10, "boundaries below are for 10");
  constexpr double kCos[4] = {0.80901699437494745, 0.30901699437494740, -0.30901699437494740,
                              -0.80901699437494745};
  constexpr double kSin[4] = {0.58778525229247314, 0.95105651629515357, 0.95105651629515357,
                              0.58778525229247314};
  int zone = static_cast<int>((z / norm + 1.0) * (kCoverageZones / 2.0));
  zone = std::min(std::max(zone, 0), kCoverageZones - 1);
  // Unrolled by hand: GCC vectorises a sample loop around this only without an inner loop.
  const double b0 = kCos[0] * y - kSin[0] * x, b1 = kCos[1] * y - kSin[1] * x;
  const double b2 = kCos[2] * y - kSin[2] * x, b3 = kCos[3] * y - kSin[3] * x;
  const int above = (b0 >= 0.0) + (b1 >= 0.0) + (b2 >= 0.0) + (b3 >= 0.0);
  const int below = (b0 <= 0.0) + (b1 <= 0.0) + (b2 <= 0.0) + (b3 <= 0.0);
  const bool upper = (y > 0.0) | ((y == 0.0) & (x >= 0.0));  // | and &: no branches.
  return zone * kCoverageSectors + (upper ? above : kCoverageSectors / 2 + below);
}
inline int CoverageCell(const Eigen::Vector3d& v) {
  return CoverageCell(v.x(), v.y(), v.z(), v.norm());
}
// The unit vector at the centre of a cell.
Eigen::Vector3d CoverageCellCentre(int cell);

struct Coverage100 {
  std::array<int, kCoverageCells> counts{};  // Samples per cell.
  double fraction = 0.0;                     // Cells hit / 100.
  // Orientations with no or few samples, in words, e.g. "no samples with the field along +Z".
  std::vector<std::string> missing;
};

// The fraction and the description of what is missing, from the samples per cell.
Coverage100 CoverageFromCounts(const std::array<int, kCoverageCells>& counts);

// Coverage of the directions of the given calibrated vectors (zero vectors are skipped).
Coverage100 ComputeCoverage(const std::vector<Eigen::Vector3d>& calibrated_ut);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_COVERAGE_H_
