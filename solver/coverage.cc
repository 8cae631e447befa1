#include "solver/coverage.h"

#include <algorithm>
#include <cmath>

namespace ironfit {
namespace {

// A cap of 45° about an axis holds about 15 of the 100 cells' centres; at least this share of
// them empty is "no samples", more than kFewShare "few samples" (a hemisphere leaves the caps
// about its equator half empty, and that is not worth a warning).
constexpr double kNoneShare = 0.75;
constexpr double kFewShare = 0.5;
constexpr double kCapCosine = 0.7071067811865476;  // cos 45°

}  // namespace

Eigen::Vector3d CoverageCellCentre(int cell) {
  const int zone = cell / kCoverageSectors;
  const int sector = cell % kCoverageSectors;
  const double z = -1.0 + (zone + 0.5) * 2.0 / kCoverageZones;
  const double phi = (sector + 0.5) * 2.0 * M_PI / kCoverageSectors;
  const double r = std::sqrt(1.0 - z * z);
  return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
}

Coverage100 ComputeCoverage(const std::vector<Eigen::Vector3d>& calibrated_ut) {
  std::array<int, kCoverageCells> counts{};
  for (const Eigen::Vector3d& c : calibrated_ut) {
    if (c.squaredNorm() > 0.0) ++counts[CoverageCell(c)];
  }
  return CoverageFromCounts(counts);
}

Coverage100 CoverageFromCounts(const std::array<int, kCoverageCells>& counts) {
  Coverage100 coverage;
  coverage.counts = counts;
  const int hit = static_cast<int>(
      std::count_if(coverage.counts.begin(), coverage.counts.end(), [](int n) { return n > 0; }));
  coverage.fraction = hit / static_cast<double>(kCoverageCells);

  static const char* const kAxisNames[6] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  for (int a = 0; a < 6; ++a) {
    const Eigen::Vector3d axis = (a % 2 == 0 ? 1.0 : -1.0) * Eigen::Vector3d::Unit(a / 2);
    int cells = 0;
    int empty = 0;
    for (int cell = 0; cell < kCoverageCells; ++cell) {
      if (CoverageCellCentre(cell).dot(axis) < kCapCosine) continue;
      ++cells;
      empty += coverage.counts[cell] == 0;
    }
    const double share = cells ? empty / static_cast<double>(cells) : 0.0;
    if (share > kFewShare) {
      coverage.missing.push_back(std::string(share >= kNoneShare ? "no" : "few") +
                                 " samples with the field along " + kAxisNames[a] +
                                 ": point the device's " + kAxisNames[a] +
                                 " axis along the field (north and down in the northern "
                                 "hemisphere)");
    }
  }
  return coverage;
}

}  // namespace ironfit
