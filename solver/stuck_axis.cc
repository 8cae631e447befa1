#include "solver/stuck_axis.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <utility>

#include "solver/equal_values.h"
#include "solver/select_nth.h"

namespace ironfit {
namespace {

constexpr int kNeighbours = 2;                 // Per side: rule 1 of stuck_axis.h.
constexpr double kFalseAlarm = 1e-3;           // Over all values tested.
constexpr double kMovingNoiseSteps = 10.0;     // Rule 2.
constexpr double kMaxNoiseResolutions = 10.0;  // Rule 2.
constexpr std::size_t kMinRepeats = 3;         // Below, no run is remarkable at all.
constexpr double kGlitchSpread = 5.0;          // Rule 1b: times the 90th percentile.
constexpr std::size_t kPercentileSamples = 100000;

// ln P(X ≥ k) for X Poisson with mean lambda, bounded from above (Chernoff), k > lambda.
double LogPoissonTailBound(double k, double lambda) {
  return k - lambda - k * std::log(k / lambda);
}

// Half the distance between the 10th and the 90th percentile: the spread of the middle 80 %,
// which a few natural samples among many stationary ones do not widen, and which samples drawn
// from both turns and pauses of a recording do fill (a median deviation would not, where the
// recording pauses more than it turns).
double HalfInterdecileRange(std::vector<double>* values) {
  if (values->empty()) return 0.0;
  const std::size_t low = values->size() / 10;
  const std::size_t high = values->size() - 1 - low;
  SelectTwo(values->begin(), values->begin() + low, values->begin() + high, values->end());
  return 0.5 * ((*values)[high] - (*values)[low]);
}

// The samples' three axes as contiguous arrays, made once: every pass here reads one axis at a
// time, and over Vector3d's stride of 3 none of them vectorised.
struct AxisColumns {
  explicit AxisColumns(const std::vector<Eigen::Vector3d>& samples_ut) {
    for (std::vector<double>& column : axis) column.resize(samples_ut.size());
    for (std::size_t i = 0; i < samples_ut.size(); ++i) {
      axis[0][i] = samples_ut[i].x();
      axis[1][i] = samples_ut[i].y();
      axis[2][i] = samples_ut[i].z();
    }
  }
  std::size_t size() const { return axis[0].size(); }
  std::vector<double> axis[3];
};

// One axis's exact values: how many there are, those seen more than once with their counts,
// sorted by value, and the mean length of a run of one value in file order.
struct AxisValues {
  std::size_t distinct = 0;
  // (value, count) of the values seen more than once: a value seen once (an unquantised spike,
  // say) between two grid values of a quantised axis says nothing about how often a grid value
  // occurs. Only these are sorted: an unquantised axis has hardly any.
  std::vector<std::pair<double, std::size_t>> repeated;
  double run_length = 1.0;
};

// A finite double's bits as an unsigned number in the double's order: negative values with every
// bit flipped, the others with the sign bit set.
inline uint64_t OrderedBits(double value) {
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  return (bits >> 63) != 0 ? ~bits : bits | (uint64_t{1} << 63);
}

// Sorts (value, count) pairs of distinct finite values by value: a radix sort of the values' bits,
// a byte a pass, skipping the bytes all share (a field's values share their exponent's high
// bits). Written here because std::sort's comparisons, guessed wrong about half the time on
// these values, made it 3 % of a service request; a radix sort does not branch on the data.
void SortByValue(std::vector<std::pair<double, std::size_t>>* pairs) {
  constexpr int kBytes = 8;
  // Every byte's counts in one pass over the pairs, the eight counts of a pair independent.
  std::vector<std::size_t> counts(kBytes * 256, 0);
  for (const auto& pair : *pairs) {
    const uint64_t key = OrderedBits(pair.first);
    for (int b = 0; b < kBytes; ++b) ++counts[b * 256 + ((key >> (8 * b)) & 0xff)];
  }
  std::vector<std::pair<double, std::size_t>> scratch(pairs->size());
  for (int b = 0; b < kBytes; ++b) {
    std::size_t* offsets = &counts[b * 256];
    if (std::find(offsets, offsets + 256, pairs->size()) != offsets + 256) continue;
    std::size_t start = 0;
    for (int digit = 0; digit < 256; ++digit) start += std::exchange(offsets[digit], start);
    for (const auto& pair : *pairs) {
      scratch[offsets[(OrderedBits(pair.first) >> (8 * b)) & 0xff]++] = pair;
    }
    pairs->swap(scratch);
  }
}

// The values of a count seen more than once, sorted by value.
std::vector<std::pair<double, std::size_t>> RepeatedByValue(
    const EqualValueCounts<double>& counts) {
  // Every value written and the end moved past the repeated ones only: no growth, and no branch
  // on the count, which a quantised axis's counts would guess wrong about half the time.
  std::vector<std::pair<double, std::size_t>> sorted(counts.distinct());
  std::size_t kept = 0;
  counts.ForEach([&sorted, &kept](double value, std::size_t count) {
    sorted[kept] = {value, count};
    kept += count > 1 ? 1 : 0;
  });
  sorted.resize(kept);
  SortByValue(&sorted);
  return sorted;
}

AxisValues CountValues(const std::vector<double>& column) {
  std::size_t changes = 0;  // Places where a new run of one value begins, after the first.
  for (std::size_t i = 1; i < column.size(); ++i) changes += column[i] != column[i - 1];
  // Of values that compare equal (0.0 and -0.0) the first in file order names them.
  EqualValueCounts<double> counts(column.size());
  for (const double value : column) {
    if (std::isfinite(value)) counts.Add(value);
  }
  AxisValues values;
  // Samples come in runs (a logger faster than the sensor, a filter): the test counts runs, not
  // samples, so that a value held by slow data is not taken for a stuck one.
  const std::size_t runs = column.empty() ? 0 : changes + 1;
  values.run_length = static_cast<double>(column.size()) / std::max<std::size_t>(1, runs);
  values.distinct = counts.distinct();
  values.repeated = RepeatedByValue(counts);
  return values;
}

// The counts of the kNeighbours repeated values on each side of repeated[i] (1 without any:
// unquantised values occur once).
// At most 2·kNeighbours counts, on the stack: this runs for every repeated value of every axis.
struct Neighbours {
  double counts[2 * kNeighbours];
  int n = 0;
  double Max() const { return *std::max_element(counts, counts + n); }
  double Mean() const { return std::accumulate(counts, counts + n, 0.0) / n; }
};

Neighbours NeighbourCounts(const AxisValues& values, int i) {
  const int n = static_cast<int>(values.repeated.size());
  Neighbours neighbours;
  for (int j = std::max(0, i - kNeighbours); j <= std::min(n - 1, i + kNeighbours); ++j) {
    if (j != i) neighbours.counts[neighbours.n++] = static_cast<double>(values.repeated[j].second);
  }
  if (neighbours.n == 0) neighbours.counts[neighbours.n++] = 1.0;
  return neighbours;
}

double LogAlpha(std::size_t tested) {
  return std::log(kFalseAlarm / (3.0 * static_cast<double>(std::max<std::size_t>(1, tested))));
}

// Rule 1 on one axis: the over-represented values with their neighbours' mean count.
std::vector<StuckAxisValue> OverRepresented(const AxisValues& values, int axis) {
  const double log_alpha = LogAlpha(values.distinct);
  std::vector<StuckAxisValue> found;
  for (int i = 0; i < static_cast<int>(values.repeated.size()); ++i) {
    const double k = static_cast<double>(values.repeated[i].second);
    if (values.repeated[i].second < kMinRepeats) continue;
    const Neighbours neighbours = NeighbourCounts(values, i);
    const double lambda = neighbours.Max();
    if (k <= lambda) continue;
    if (LogPoissonTailBound(k / values.run_length, lambda / values.run_length) < log_alpha) {
      found.push_back(
          {axis, values.repeated[i].first, values.repeated[i].second, neighbours.Mean()});
    }
  }
  return found;
}

// Rule 1b's glitches: samples off the midpoint of their two neighbours in file order, on one axis
// alone, by more than that axis's threshold: kMovingNoiseSteps noise steps and kGlitchSpread times
// the 90th percentile of that offset. Why the percentile: a recording whose turn is coarsely
// sampled has natural offsets of many noise steps at each reversal (datasets/wwr-magcal: up to 18
// steps, 5.6 times the 90th percentile on x; the other bundled recordings 2.5 times); the 90th
// percentile stays a natural offset up to 10 % of stuck samples.
struct Glitches {
  EqualValueCounts<double> by_value[3];
  std::size_t count[3] = {0, 0, 0};
};

// |mᵢ − (mᵢ₋₁ + mᵢ₊₁)/2| on one axis, for 0 < i < n − 1; computed where it is needed, not kept:
// arrays of it for a million samples cost more in memory traffic.
inline double MidpointOffset(const std::vector<double>& column, std::size_t i) {
  return std::abs(column[i] - 0.5 * (column[i - 1] + column[i + 1]));
}

Eigen::Vector3d GlitchThresholds(const AxisColumns& columns, const Eigen::Vector3d& noise_steps) {
  Eigen::Vector3d thresholds = kMovingNoiseSteps * noise_steps;
  const std::size_t n = columns.size();
  // A strided subset of at most kPercentileSamples offsets: the percentile, not every sample.
  const std::size_t stride = std::max<std::size_t>(1, n / kPercentileSamples);
  std::vector<double> offsets;
  offsets.reserve(n / stride + 1);
  for (int axis = 0; axis < 3 && n > 2; ++axis) {
    offsets.clear();
    for (std::size_t i = 1; i + 1 < n; i += stride) {
      const double off = MidpointOffset(columns.axis[axis], i);
      offsets.push_back(std::isfinite(off) ? off : 0);
    }
    const auto p90 = offsets.begin() + offsets.size() * 9 / 10;
    SelectNth(offsets.begin(), p90, offsets.end());
    thresholds[axis] = std::max(thresholds[axis], kGlitchSpread * *p90);
  }
  return thresholds;
}

Glitches FindGlitches(const AxisColumns& columns, const Eigen::Vector3d& noise_steps) {
  const Eigen::Vector3d thresholds = GlitchThresholds(columns, noise_steps);
  Glitches glitches;
  for (std::size_t i = 1; i + 1 < columns.size(); ++i) {
    const bool beyond[3] = {MidpointOffset(columns.axis[0], i) > thresholds[0],
                            MidpointOffset(columns.axis[1], i) > thresholds[1],
                            MidpointOffset(columns.axis[2], i) > thresholds[2]};
    if (beyond[0] + beyond[1] + beyond[2] != 1) continue;
    const int axis = beyond[0] ? 0 : (beyond[1] ? 1 : 2);
    const double value = columns.axis[axis][i];
    if (!std::isfinite(value)) continue;
    ++glitches.count[axis];
    glitches.by_value[axis].Add(value);
  }
  return glitches;
}

// How often `value_ut` occurs naturally on `axis`: the mean count of the kNeighbours grid values
// on each side of it (`resolution_ut` apart), those never seen included. Rule 1 takes its
// repeated neighbours instead, an overestimate where most grid values occur once or never (1139
// samples over 670 grid values in datasets/wwr-magcal): right for a test that should err toward
// not flagging, too many samples given back once the value is known to be stuck.
double NaturalCount(const std::vector<double>& column, double value_ut, double resolution_ut) {
  const double reach_ut = (kNeighbours + 0.5) * resolution_ut;
  std::size_t near = 0;
  for (const double v : column) near += v != value_ut && std::abs(v - value_ut) < reach_ut;
  return static_cast<double>(near) / (2.0 * kNeighbours);
}

// Rule 1b on one axis: the values held by more glitches than the axis's glitch rate explains.
std::vector<StuckAxisValue> HeldByGlitches(const AxisColumns& columns, const Glitches& glitches,
                                           const AxisValues& values, int axis,
                                           double resolution_ut) {
  const double glitch_rate = static_cast<double>(glitches.count[axis]) /
                             static_cast<double>(std::max<std::size_t>(1, columns.size()));
  const double log_alpha = LogAlpha(glitches.by_value[axis].distinct());
  std::vector<StuckAxisValue> found;
  glitches.by_value[axis].ForEach([&](double value, std::size_t held) {
    if (held < kMinRepeats) return;
    const auto at = std::lower_bound(values.repeated.begin(), values.repeated.end(),
                                     std::make_pair(value, std::size_t{0}));
    if (at == values.repeated.end() || at->first != value) return;
    const double lambda = static_cast<double>(at->second) * glitch_rate;
    if (static_cast<double>(held) <= lambda) return;
    if (LogPoissonTailBound(static_cast<double>(held), lambda) >= log_alpha) return;
    // The natural holders are at most those that are not glitches.
    const double natural = std::min(NaturalCount(columns.axis[axis], value, resolution_ut),
                                    static_cast<double>(at->second - held));
    found.push_back({axis, value, at->second, natural});
  });
  return found;
}

// The smallest positive value (+∞ without any), by selects rather than branches: a quantised axis's
// differences are 0 about as often as not, and a branch on it, guessed wrong each time, was a
// quarter of this search's time. Not inlined, and in four running minima: inlined into the
// search, GCC kept the one minimum in memory, a store and a load on every value's path.
__attribute__((noinline)) double SmallestPositive(const std::vector<double>& values) {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  double smallest[4] = {kNone, kNone, kNone, kNone};
  const std::size_t n = values.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double candidate = values[i] > 0.0 ? values[i] : kNone;
    double& lane = smallest[i % 4];
    lane = candidate < lane ? candidate : lane;
  }
  const double low = smallest[0] < smallest[1] ? smallest[0] : smallest[1];
  const double high = smallest[2] < smallest[3] ? smallest[2] : smallest[3];
  return low < high ? low : high;
}

// Rule 2's noise step of each axis: the median |difference| of consecutive samples, at least
// the smallest non-zero one (the axis's resolution) and at most kMaxNoiseResolutions of those
// (samples not in time order, as a synthetic set, have consecutive differences of the field's
// size; rule 1 only finds a stationary device whose axis's noise is within a count or two).
Eigen::Vector3d NoiseSteps(const AxisColumns& columns, Eigen::Vector3d* resolutions) {
  Eigen::Vector3d steps = Eigen::Vector3d::Zero();
  resolutions->setZero();
  const std::size_t n = columns.size();
  if (n < 2) return steps;
  // The median of a strided subset of at most kPercentileSamples differences; the resolution,
  // a minimum, of every one.
  const std::size_t stride = std::max<std::size_t>(1, n / kPercentileSamples);
  std::vector<double> differences(n - 1);
  std::vector<double> strided;
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<double>& column = columns.axis[axis];
    for (std::size_t i = 1; i < n; ++i) differences[i - 1] = std::abs(column[i] - column[i - 1]);
    double resolution = SmallestPositive(differences);
    for (double& d : differences) d = std::isfinite(d) ? d : 0.0;
    double median = 0.0;
    if (stride == 1) {
      median = Median(differences);
    } else {
      strided.clear();
      for (std::size_t i = stride - 1; i < differences.size(); i += stride) {
        strided.push_back(differences[i]);
      }
      median = Median(strided);
    }
    if (!std::isfinite(resolution)) resolution = 0.0;
    (*resolutions)[axis] = resolution;
    steps[axis] = std::max(resolution, std::min(median, kMaxNoiseResolutions * resolution));
  }
  return steps;
}

// Rule 3's range of each axis: its 5th and 95th percentiles.
void InteriorRanges(const AxisColumns& columns, Eigen::Vector3d* low_ut, Eigen::Vector3d* high_ut) {
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> values;  // The finite ones: a selection has no order for NaN.
    values.reserve(columns.size());
    for (const double v : columns.axis[axis]) {
      if (std::isfinite(v)) values.push_back(v);
    }
    if (values.empty()) {  // No interior.
      (*low_ut)[axis] = std::numeric_limits<double>::infinity();
      (*high_ut)[axis] = -std::numeric_limits<double>::infinity();
      continue;
    }
    const std::size_t low = values.size() / 20;
    const std::size_t high = values.size() - 1 - low;
    SelectTwo(values.begin(), values.begin() + low, values.begin() + high, values.end());
    (*low_ut)[axis] = values[low];
    (*high_ut)[axis] = values[high];
  }
}

// Rule 2 for one candidate: whether another axis moves among the samples that hold it.
bool OthersMove(const AxisColumns& columns, const StuckAxisValue& candidate,
                const Eigen::Vector3d& noise_steps) {
  const std::vector<double>& held = columns.axis[candidate.axis];
  for (int other = 0; other < 3; ++other) {
    if (other == candidate.axis) continue;
    std::vector<double> values;
    values.reserve(candidate.count);
    for (std::size_t i = 0; i < held.size(); ++i) {
      const double v = columns.axis[other][i];
      if (held[i] == candidate.value_ut && std::isfinite(v)) values.push_back(v);
    }
    if (HalfInterdecileRange(&values) > kMovingNoiseSteps * noise_steps[other]) return true;
  }
  return false;
}

}  // namespace

StuckAxisSamples FindStuckAxisSamples(const std::vector<Eigen::Vector3d>& samples_ut) {
  StuckAxisSamples result;
  result.stuck.assign(samples_ut.size(), 0);
  const AxisColumns columns(samples_ut);
  Eigen::Vector3d resolutions;
  const Eigen::Vector3d noise_steps = NoiseSteps(columns, &resolutions);
  const Glitches glitches = FindGlitches(columns, noise_steps);
  std::vector<StuckAxisValue> candidates;
  for (int axis = 0; axis < 3; ++axis) {
    const AxisValues values = CountValues(columns.axis[axis]);
    std::vector<StuckAxisValue> found = OverRepresented(values, axis);
    for (const StuckAxisValue& v :
         HeldByGlitches(columns, glitches, values, axis, resolutions[axis])) {
      const bool already = std::any_of(found.begin(), found.end(), [&v](const StuckAxisValue& f) {
        return f.value_ut == v.value_ut;
      });
      if (!already) found.push_back(v);
    }
    candidates.insert(candidates.end(), found.begin(), found.end());
  }
  if (candidates.empty()) return result;
  Eigen::Vector3d low_ut, high_ut;
  InteriorRanges(columns, &low_ut, &high_ut);
  for (const StuckAxisValue& candidate : candidates) {
    const bool interior =
        candidate.value_ut > low_ut[candidate.axis] && candidate.value_ut < high_ut[candidate.axis];
    if (interior && OthersMove(columns, candidate, noise_steps)) {
      result.values.push_back(candidate);
    }
  }
  for (const StuckAxisValue& v : result.values) {
    const std::vector<double>& column = columns.axis[v.axis];
    for (std::size_t i = 0; i < column.size(); ++i) {
      if (column[i] == v.value_ut) result.stuck[i] = 1;
    }
  }
  for (uint8_t s : result.stuck) result.count += s;
  return result;
}

void GiveBackNatural(const std::vector<Eigen::Vector3d>& samples_ut, const Calibration& calibration,
                     StuckAxisSamples* stuck) {
  for (const StuckAxisValue& v : stuck->values) {
    std::vector<std::pair<double, std::size_t>> by_distance;  // |norm − radius|, sample.
    for (std::size_t i = 0; i < samples_ut.size(); ++i) {
      if (!stuck->stuck[i] || samples_ut[i][v.axis] != v.value_ut) continue;
      const double norm_ut = calibration.Apply(samples_ut[i]).norm();
      by_distance.push_back({std::abs(norm_ut - calibration.radius_ut), i});
    }
    const std::size_t give_back =
        std::min(by_distance.size(), static_cast<std::size_t>(std::lround(v.expected)));
    std::partial_sort(by_distance.begin(), by_distance.begin() + give_back, by_distance.end());
    for (std::size_t k = 0; k < give_back; ++k) stuck->stuck[by_distance[k].second] = 0;
    stuck->count -= give_back;
  }
}

std::vector<Eigen::Vector3d> WithoutStuck(const std::vector<Eigen::Vector3d>& samples_ut,
                                          const StuckAxisSamples& stuck) {
  std::vector<Eigen::Vector3d> kept_ut;
  kept_ut.reserve(samples_ut.size() - stuck.count);
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    if (!stuck.stuck[i]) kept_ut.push_back(samples_ut[i]);
  }
  return kept_ut;
}

}  // namespace ironfit
