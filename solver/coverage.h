// How much of the sphere of field directions the samples cover.
//
// The sphere is cut into 100 cells of equal area: 10 zones of equal height in z (equal height
// means equal area, Archimedes), each cut into 10 sectors of 36° of longitude. The coverage is
// the fraction of cells that hold at least one calibrated direction.
#ifndef IRONFIT_SOLVER_COVERAGE_H_
#define IRONFIT_SOLVER_COVERAGE_H_

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace ironfit {

inline constexpr int kCoverageZones = 10;
inline constexpr int kCoverageSectors = 10;
inline constexpr int kCoverageCells = kCoverageZones * kCoverageSectors;

// The cell of a direction: zone · kCoverageSectors + sector; zone 0 is around −z.
int CoverageCell(const Eigen::Vector3d& direction);
// The same for a vector whose norm is known (> 0), without normalising it.
int CoverageCell(const Eigen::Vector3d& vector, double norm);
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
