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

// Empty regions of fewer cells are left unsaid: a sparse but whole recording leaves single
// cells empty by chance; three connected ones (3 % of the sphere, a cap of 20°) it does not.
constexpr int kMinHoleCells = 3;
constexpr int kMaxHoles = 3;  // The largest holes are what to fix first; more is noise.
constexpr double kRadToDeg = 180.0 / M_PI;

// A direction in device axes that the advice can name: an axis ("-Z"), midway between two
// ("+Y and -Z") or between three ("+X, +Y and -Z"): 26 directions; every direction is within
// 27.5° of one, about the grid's resolution.
struct NamedDirection {
  Eigen::Vector3d unit;
  std::string name;
  int axes = 0;
};

std::vector<NamedDirection> MakeNamedDirections() {
  static const char* const kAxis[3] = {"X", "Y", "Z"};
  std::vector<NamedDirection> directions;
  for (int sx = -1; sx <= 1; ++sx) {
    for (int sy = -1; sy <= 1; ++sy) {
      for (int sz = -1; sz <= 1; ++sz) {
        const int signs[3] = {sx, sy, sz};
        NamedDirection d{Eigen::Vector3d(sx, sy, sz), "", 0};
        if (d.unit.squaredNorm() == 0.0) continue;
        d.unit.normalize();
        std::vector<std::string> parts;
        for (int a = 0; a < 3; ++a) {
          if (signs[a] != 0) parts.push_back((signs[a] > 0 ? "+" : "-") + std::string(kAxis[a]));
        }
        d.axes = static_cast<int>(parts.size());
        for (std::size_t i = 0; i < parts.size(); ++i) {
          d.name += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
        }
        directions.push_back(d);
      }
    }
  }
  return directions;
}

// Made once: 26 names of strings per coverage were a tenth of its time.
const std::vector<NamedDirection>& NamedDirections() {
  static const std::vector<NamedDirection> directions = MakeNamedDirections();
  return directions;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * kRadToDeg;
}

struct Hole {
  Eigen::Vector3d unit;
  double radius_deg;
};

// The motion that fills a hole about a direction: with it pointing straight down, turning the
// device about the vertical makes the field circle it at 90° − inclination.
std::string HoleAdvice(const NamedDirection& d, double radius_deg) {
  const int shown_deg = static_cast<int>(radius_deg / 5.0) * 5;  // Whole 5° steps, rounded down.
  const std::string what = d.axes == 1 ? "its " + d.name + " axis"
                                       : "the direction midway between its " + d.name + " axes";
  // Why the motion works is in docs/method.md ("Missing orientations"), not in every message.
  return "no samples with the field within about " + std::to_string(shown_deg) + "° of " + d.name +
         ": tilt the device so that " + what +
         " points straight down and turn it once about the vertical";
}

// Whether two cells touch, at an edge or a corner: neighbouring sectors of a zone (around the
// circle), the same or a neighbouring sector of the next zone, and every pair of a polar zone
// (they meet at the pole).
bool CellsTouch(int a, int b) {
  const int zone_a = a / kCoverageSectors, zone_b = b / kCoverageSectors;
  const int apart = std::abs(a % kCoverageSectors - b % kCoverageSectors);
  const bool near_sector = std::min(apart, kCoverageSectors - apart) <= 1;
  if (zone_a == zone_b) return near_sector || zone_a == 0 || zone_a == kCoverageZones - 1;
  return std::abs(zone_a - zone_b) == 1 && near_sector;
}

// Each cell's touching cells (CellsTouch), listed once: the search below asked CellsTouch of
// every pair of cells for each cell it reached.
using Neighbourhoods = std::array<std::vector<int>, kCoverageCells>;
const Neighbourhoods& CellNeighbours() {
  static const Neighbourhoods neighbours = [] {
    Neighbourhoods made;
    for (int a = 0; a < kCoverageCells; ++a) {
      for (int b = 0; b < kCoverageCells; ++b) {
        if (b != a && CellsTouch(a, b)) made[a].push_back(b);
      }
    }
    return made;
  }();
  return neighbours;
}

// The connected regions of empty cells, each as its cells.
std::vector<std::vector<int>> EmptyRegions(const std::array<int, kCoverageCells>& counts) {
  const Neighbourhoods& neighbours = CellNeighbours();
  std::vector<std::vector<int>> regions;
  std::array<bool, kCoverageCells> seen{};
  for (int start = 0; start < kCoverageCells; ++start) {
    if (counts[start] > 0 || seen[start]) continue;
    std::vector<int> region = {start};
    seen[start] = true;
    for (std::size_t k = 0; k < region.size(); ++k) {  // Breadth first; region grows.
      for (const int cell : neighbours[region[k]]) {
        if (counts[cell] == 0 && !seen[cell]) {
          seen[cell] = true;
          region.push_back(cell);
        }
      }
    }
    regions.push_back(std::move(region));
  }
  return regions;
}

// The largest empty regions of the sphere that no message already said (`said`: the axes of
// the whole-axis messages, each with its 45° cap), largest first, each named by the nearest of
// the 26 named directions to its centre (the mean of its cells' centres: the cells have equal
// area) and sized as the cap of its area, 1 − cos r = 2·cells/100.
std::vector<std::string> PartialHoles(const std::array<int, kCoverageCells>& counts,
                                      const std::vector<Hole>& said) {
  std::vector<std::vector<int>> regions = EmptyRegions(counts);
  std::stable_sort(regions.begin(), regions.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  const std::vector<NamedDirection>& names = NamedDirections();
  std::vector<std::string> advice;
  for (const std::vector<int>& region : regions) {
    const int cells = static_cast<int>(region.size());
    if (cells < kMinHoleCells || static_cast<int>(advice.size()) == kMaxHoles) break;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const int cell : region) centre += CoverageCellCentre(cell);
    if (centre.norm() < 1e-9) continue;  // A band all round: no one direction to name.
    centre.normalize();
    const bool inside = std::any_of(said.begin(), said.end(), [&](const Hole& hole) {
      return AngleDeg(hole.unit, centre) < hole.radius_deg;
    });
    if (inside) continue;
    const auto nearest = std::max_element(
        names.begin(), names.end(),
        [&](const auto& x, const auto& y) { return x.unit.dot(centre) < y.unit.dot(centre); });
    const double radius_deg =
        std::acos(std::max(-1.0, 1.0 - 2.0 * cells / kCoverageCells)) * kRadToDeg;
    advice.push_back(HoleAdvice(*nearest, radius_deg));
  }
  return advice;
}

}  // namespace

namespace {

Eigen::Vector3d ComputeCellCentre(int cell) {
  const int zone = cell / kCoverageSectors;
  const int sector = cell % kCoverageSectors;
  const double z = -1.0 + (zone + 0.5) * 2.0 / kCoverageZones;
  const double phi = (sector + 0.5) * 2.0 * M_PI / kCoverageSectors;
  const double r = std::sqrt(1.0 - z * z);
  return Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z);
}

}  // namespace

Eigen::Vector3d CoverageCellCentre(int cell) {
  // Made once: every coverage asks for each centre six times, and the sine and cosine were a
  // twentieth of a small fit's time.
  static const std::array<Eigen::Vector3d, kCoverageCells> centres = [] {
    std::array<Eigen::Vector3d, kCoverageCells> made;
    for (int c = 0; c < kCoverageCells; ++c) made[c] = ComputeCellCentre(c);
    return made;
  }();
  return centres[cell];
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
  std::vector<Hole> said;  // The axes named below, each with its 45° cap.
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
      said.push_back({axis, 45.0});
    }
  }
  // Then the partial gaps that no whole axis explains, e.g. between -Z and +Y.
  for (std::string& hole : PartialHoles(coverage.counts, said)) {
    coverage.missing.push_back(std::move(hole));
  }
  return coverage;
}

}  // namespace ironfit
