#include "tests/gross_values.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

#include "io/samples_csv.h"
#include "solver/ellipsoid_fit.h"
#include "solver/synthetic.h"

namespace ironfit {
namespace {

constexpr double kHmcOverflowCounts = -4096.0;  // HMC5883L datasheet, data output registers.
constexpr double kSpikeMinFields = 5.0;
constexpr double kSpikeMaxFields = 20.0;
// The acceptance: 2 standard errors of the clean fit, and 10 % of the true outlier count.
constexpr double kMaxZ = 2.0;
constexpr double kCountTolerance = 0.10;

// The int16 count with its two bytes exchanged, as a misordered I2C read gives it.
double ByteSwapped(double counts) {
  const long clamped = std::lround(std::min(32767.0, std::max(-32768.0, counts)));
  const uint16_t bits = static_cast<uint16_t>(static_cast<int16_t>(clamped));
  const uint16_t swapped = static_cast<uint16_t>((bits >> 8) | (bits << 8));
  return static_cast<int16_t>(swapped);
}

// The replaced value of one row, in counts, for the kinds that act on counts.
Eigen::Vector3d GrossCounts(GrossKind kind, Eigen::Vector3d counts, int axis, double stuck) {
  switch (kind) {
    case GrossKind::kSentinel:
      counts[axis] = kHmcOverflowCounts;
      break;
    case GrossKind::kByteSwap:
      counts[axis] = ByteSwapped(counts[axis]);
      break;
    case GrossKind::kZero:
      counts.setZero();
      break;
    case GrossKind::kStuck:
      counts[0] = stuck;  // x is the stuck axis.
      break;
    case GrossKind::kSpike:
      break;
  }
  return counts;
}

}  // namespace

const char* GrossKindName(GrossKind kind) {
  switch (kind) {
    case GrossKind::kSentinel:
      return "sentinel -4096";
    case GrossKind::kByteSwap:
      return "byte swap";
    case GrossKind::kZero:
      return "zero rows";
    case GrossKind::kStuck:
      return "stuck axis";
    case GrossKind::kSpike:
      return "spike 5-20x";
  }
  return "?";
}

std::vector<Eigen::Vector3d> Recording::FieldUt() const {
  std::vector<Eigen::Vector3d> field_ut;
  field_ut.reserve(values.size());
  for (const Eigen::Vector3d& v : values) field_ut.push_back(v * counts_per_value * ut_per_count);
  return field_ut;
}

bool LoadRecording(const std::string& path, const std::string& name, double counts_per_value,
                   double ut_per_count, Recording* recording) {
  SampleTable table;
  const Status status = ReadSamplesCsvFile(path, SamplesCsvOptions(), &table);
  if (!status.ok()) {
    std::fprintf(stderr, "%s: %s\n", path.c_str(), status.message().c_str());
    return false;
  }
  recording->name = name;
  recording->values = table.values;
  recording->counts_per_value = counts_per_value;
  recording->ut_per_count = ut_per_count;
  return true;
}

Recording SyntheticRecording(uint64_t seed) {
  SyntheticOptions options;
  options.distortion =
      DistortionFromAxes(Eigen::Vector3d(1.1, 1.0, 0.92), Eigen::Vector3d(20, -30, 45));
  options.seed = seed;
  Recording recording;
  recording.name = "synthetic";
  recording.values = MakeSyntheticSamples(options).field_ut;  // µT: one value is one µT.
  recording.counts_per_value = 1.0 / 0.15;                    // AK8963: 0.15 µT per count.
  recording.ut_per_count = 0.15;
  return recording;
}

Contaminated InjectGross(const Recording& recording, GrossKind kind, double fraction,
                         const ImuCalibration& clean, uint64_t seed) {
  std::mt19937_64 random(seed);
  const std::size_t n = recording.values.size();
  std::vector<std::size_t> rows(n);
  std::iota(rows.begin(), rows.end(), 0);
  std::shuffle(rows.begin(), rows.end(), random);
  Contaminated out;
  out.field_ut = recording.FieldUt();
  out.injected.assign(n, 0);
  out.injected_count = static_cast<std::size_t>(std::lround(fraction * n));
  std::uniform_int_distribution<int> any_axis(0, 2);
  std::uniform_real_distribution<double> spike(kSpikeMinFields, kSpikeMaxFields);
  std::normal_distribution<double> gauss;
  const double stuck = recording.values[rows[0]].x() * recording.counts_per_value;
  const double field_ut = clean.fit_start.average_ut;
  for (std::size_t k = 0; k < out.injected_count; ++k) {
    const std::size_t row = rows[k];
    out.injected[row] = 1;
    if (kind == GrossKind::kSpike) {
      const Eigen::Vector3d direction =
          Eigen::Vector3d(gauss(random), gauss(random), gauss(random)).normalized();
      out.field_ut[row] = clean.fit.calibration.offset_ut + direction * spike(random) * field_ut;
      continue;
    }
    const Eigen::Vector3d counts =
        (recording.values[row] * recording.counts_per_value).array().round();
    out.field_ut[row] = GrossCounts(kind, counts, any_axis(random), stuck) * recording.ut_per_count;
  }
  return out;
}

ImuCalibration CalibrateClean(const std::vector<Eigen::Vector3d>& field_ut) {
  return CalibrateImu("0", field_ut, SampleCounts{field_ut.size(), 0, 0, 0}, CalibrateOptions());
}

RobustnessResult MeasureRobustness(const Recording& recording, const ImuCalibration& clean,
                                   GrossKind kind, double fraction, uint64_t seed) {
  const Contaminated data = InjectGross(recording, kind, fraction, clean, seed);
  RobustnessResult result;
  result.injected = data.injected_count;
  std::vector<uint8_t> by_rule;
  OutliersByRule(data.field_ut, clean.fit.robust_calibration, clean.fit.residual_space,
                 clean.fit.outlier_threshold_ut, 1, &by_rule);
  for (std::size_t i = 0; i < data.field_ut.size(); ++i) {
    if (data.injected[i]) result.separable += by_rule[i];
    if (!data.injected[i]) result.truth += clean.fit.outlier[i];
  }
  // A stuck axis is found by its repeated value, not its residual (solver/stuck_axis.h): all
  // its rows are outliers.
  result.truth += kind == GrossKind::kStuck ? result.injected : result.separable;
  const ImuCalibration fit = CalibrateClean(data.field_ut);
  result.fit_ok = fit.fit_ok;
  result.message = fit.status.message();
  if (!fit.fit_ok) return result;
  result.found = fit.fit.outliers;
  const Eigen::Vector3d offset_z = (fit.fit.calibration.offset_ut - clean.fit.calibration.offset_ut)
                                       .cwiseQuotient(clean.fit.offset_stddev_ut);
  result.max_z = offset_z.cwiseAbs().maxCoeff();
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      const double delta =
          fit.fit.calibration.soft_iron(i, j) - clean.fit.calibration.soft_iron(i, j);
      result.max_z = std::max(result.max_z, std::abs(delta) / clean.fit.soft_iron_stddev(i, j));
    }
  }
  const double count_error =
      std::abs(static_cast<double>(result.found) - static_cast<double>(result.truth));
  result.pass = result.max_z <= kMaxZ && count_error <= kCountTolerance * result.truth;
  return result;
}

}  // namespace ironfit
