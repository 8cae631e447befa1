#include "solver/stuck_axis.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace ironfit {
namespace {

constexpr int kNeighbours = 2;                 // Per side: rule 1 of stuck_axis.h.
constexpr double kFalseAlarm = 1e-3;           // Over all values tested.
constexpr double kMovingNoiseSteps = 10.0;     // Rule 2.
constexpr double kMaxNoiseResolutions = 10.0;  // Rule 2.
constexpr std::size_t kMinRepeats = 3;         // Below, no run is remarkable at all.

// ln P(X ≥ k) for X Poisson with mean lambda, bounded from above (Chernoff), k > lambda.
double LogPoissonTailBound(double k, double lambda) {
  return k - lambda - k * std::log(k / lambda);
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto middle = values.begin() + values.size() / 2;
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

// Half the distance between the 10th and the 90th percentile: the spread of the middle 80 %,
// which a few natural samples among many stationary ones do not widen, and which samples drawn
// from both turns and pauses of a recording do fill (a median deviation would not, where the
// recording pauses more than it turns).
double HalfInterdecileRange(std::vector<double>* values) {
  if (values->empty()) return 0.0;
  const std::size_t low = values->size() / 10;
  const std::size_t high = values->size() - 1 - low;
  std::nth_element(values->begin(), values->begin() + low, values->end());
  const double low_value = (*values)[low];
  std::nth_element(values->begin(), values->begin() + high, values->end());
  return 0.5 * ((*values)[high] - low_value);
}

// A hash of a double's bits, mixed by one multiplication: std::hash<double> hashes the bytes
// (murmur), which took a tenth of a 1M-sample run here. 0.0 and -0.0 compare equal, so they
// hash alike.
struct ValueHash {
  std::size_t operator()(double value) const {
    uint64_t bits = 0;
    if (value != 0.0) std::memcpy(&bits, &value, sizeof(bits));
    bits *= 0x9E3779B97F4A7C15ull;
    return static_cast<std::size_t>(bits ^ (bits >> 32));
  }
};

// Rule 1 on one axis: the over-represented values with their neighbours' median count.
std::vector<StuckAxisValue> OverRepresented(const std::vector<Eigen::Vector3d>& samples_ut,
                                            int axis) {
  std::unordered_map<double, std::size_t, ValueHash> counts;
  counts.reserve(4096);
  std::size_t runs = 0;  // Maximal runs of one value in file order.
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    const double value = samples_ut[i][axis];
    if (std::isfinite(value)) ++counts[value];
    runs += i == 0 || value != samples_ut[i - 1][axis];
  }
  // Samples come in runs (a logger faster than the sensor, a filter): the test counts runs, not
  // samples, so that a value held by slow data is not taken for a stuck one.
  const double run_length = static_cast<double>(samples_ut.size()) / std::max<std::size_t>(1, runs);
  std::vector<std::pair<double, std::size_t>> sorted(counts.begin(), counts.end());
  std::sort(sorted.begin(), sorted.end());
  const double log_alpha = std::log(kFalseAlarm / (3.0 * std::max<std::size_t>(1, sorted.size())));
  // The values seen more than once: a value seen once (an unquantised spike, say) between two
  // grid values of a quantised axis says nothing about how often a grid value occurs.
  std::vector<std::pair<double, std::size_t>> repeated;
  for (const auto& value_count : sorted) {
    if (value_count.second > 1) repeated.push_back(value_count);
  }
  std::vector<StuckAxisValue> found;
  const int n = static_cast<int>(repeated.size());
  for (int i = 0; i < n; ++i) {
    const double k = static_cast<double>(repeated[i].second);
    if (repeated[i].second < kMinRepeats) continue;
    std::vector<double> neighbours;
    for (int j = std::max(0, i - kNeighbours); j <= std::min(n - 1, i + kNeighbours); ++j) {
      if (j != i) neighbours.push_back(static_cast<double>(repeated[j].second));
    }
    // Without repeated neighbours (unquantised values), a value occurs once.
    if (neighbours.empty()) neighbours.push_back(1.0);
    const double lambda = *std::max_element(neighbours.begin(), neighbours.end());
    if (k <= lambda) continue;
    if (LogPoissonTailBound(k / run_length, lambda / run_length) < log_alpha) {
      const double mean = std::accumulate(neighbours.begin(), neighbours.end(), 0.0) /
                          static_cast<double>(neighbours.size());
      found.push_back({axis, repeated[i].first, repeated[i].second, mean});
    }
  }
  return found;
}

// Rule 2's noise step of each axis: the median |difference| of consecutive samples, at least
// the smallest non-zero one (the axis's resolution) and at most kMaxNoiseResolutions of those
// (samples not in time order, as a synthetic set, have consecutive differences of the field's
// size; rule 1 only finds a stationary device whose axis's noise is within a count or two).
Eigen::Vector3d NoiseSteps(const std::vector<Eigen::Vector3d>& samples_ut) {
  Eigen::Vector3d steps = Eigen::Vector3d::Zero();
  if (samples_ut.size() < 2) return steps;
  std::vector<double> differences(samples_ut.size() - 1);
  for (int axis = 0; axis < 3; ++axis) {
    double resolution = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < samples_ut.size(); ++i) {
      const double d = std::abs(samples_ut[i][axis] - samples_ut[i - 1][axis]);
      differences[i - 1] = std::isfinite(d) ? d : 0.0;
      if (d > 0.0 && d < resolution) resolution = d;
    }
    const double median = Median(differences);
    if (!std::isfinite(resolution)) resolution = 0.0;
    steps[axis] = std::max(resolution, std::min(median, kMaxNoiseResolutions * resolution));
  }
  return steps;
}

// Rule 3's range of each axis: its 5th and 95th percentiles.
void InteriorRanges(const std::vector<Eigen::Vector3d>& samples_ut, Eigen::Vector3d* low_ut,
                    Eigen::Vector3d* high_ut) {
  std::vector<double> values(samples_ut.size());
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t i = 0; i < samples_ut.size(); ++i) values[i] = samples_ut[i][axis];
    const std::size_t low = values.size() / 20;
    const std::size_t high = values.size() - 1 - low;
    std::nth_element(values.begin(), values.begin() + low, values.end());
    (*low_ut)[axis] = values[low];
    std::nth_element(values.begin(), values.begin() + high, values.end());
    (*high_ut)[axis] = values[high];
  }
}

// Rule 2 for one candidate: whether another axis moves among the samples that hold it.
bool OthersMove(const std::vector<Eigen::Vector3d>& samples_ut, const StuckAxisValue& candidate,
                const Eigen::Vector3d& noise_steps) {
  for (int other = 0; other < 3; ++other) {
    if (other == candidate.axis) continue;
    std::vector<double> values;
    for (const Eigen::Vector3d& m : samples_ut) {
      if (m[candidate.axis] == candidate.value_ut) values.push_back(m[other]);
    }
    if (HalfInterdecileRange(&values) > kMovingNoiseSteps * noise_steps[other]) return true;
  }
  return false;
}

}  // namespace

StuckAxisSamples FindStuckAxisSamples(const std::vector<Eigen::Vector3d>& samples_ut) {
  StuckAxisSamples result;
  result.stuck.assign(samples_ut.size(), 0);
  std::vector<StuckAxisValue> candidates;
  for (int axis = 0; axis < 3; ++axis) {
    for (const StuckAxisValue& v : OverRepresented(samples_ut, axis)) candidates.push_back(v);
  }
  if (candidates.empty()) return result;
  const Eigen::Vector3d noise_steps = NoiseSteps(samples_ut);
  Eigen::Vector3d low_ut, high_ut;
  InteriorRanges(samples_ut, &low_ut, &high_ut);
  for (const StuckAxisValue& candidate : candidates) {
    const bool interior =
        candidate.value_ut > low_ut[candidate.axis] && candidate.value_ut < high_ut[candidate.axis];
    if (interior && OthersMove(samples_ut, candidate, noise_steps)) {
      result.values.push_back(candidate);
    }
  }
  for (const StuckAxisValue& v : result.values) {
    for (std::size_t i = 0; i < samples_ut.size(); ++i) {
      if (samples_ut[i][v.axis] == v.value_ut) result.stuck[i] = 1;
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
