#include "solver/imu_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ironfit {
namespace {

// Earth's field at the surface spans about 22..67 µT; a radius far outside suggests the input
// unit is not µT.
constexpr double kEarthFieldMinUt = 15.0;
constexpr double kEarthFieldMaxUt = 100.0;
// Above this share of exact repeats, the logger sampled faster than the sensor updated.
constexpr double kRepeatWarningFraction = 0.2;
constexpr std::size_t kFewSamples = 100;

std::string Format(const char* format, double a, double b = 0, double c = 0) {
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

// Samples equal to an earlier one. Sorting a copy is O(n log n) and needs no hash of doubles.
std::size_t CountRepeats(std::vector<Eigen::Vector3d> samples) {
  auto less = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(samples.begin(), samples.end(), less);
  std::size_t repeats = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) repeats += samples[i] == samples[i - 1];
  return repeats;
}

}  // namespace

ImuCalibration CalibrateImu(const std::string& imu, const std::vector<Eigen::Vector3d>& samples_ut,
                            const SampleCounts& counts, const CalibrateOptions& options) {
  ImuCalibration result;
  result.imu = imu;
  result.samples = counts;
  result.samples.used = samples_ut.size();
  if (counts.saturated > 0) {
    result.warnings.push_back(
        Format("%.0f samples (%.1f %%) reached the sensor's output limit "
               "(saturated) and were left out",
               counts.saturated, 100.0 * counts.saturated / counts.read));
  }
  if (samples_ut.size() < options.min_samples) {
    result.status = Status::Undetermined(
        "only " + std::to_string(samples_ut.size()) + " usable samples" +
        (counts.saturated ? " (" + std::to_string(counts.saturated) + " saturated)" : "") +
        "; at least " + std::to_string(options.min_samples) +
        " are needed: record while turning the device through all orientations");
    return result;
  }
  result.status = ComputeMinMax(samples_ut, &result.minmax);
  if (!result.status.ok()) return result;

  const MinMaxCalibration& minmax = result.minmax;
  Calibration offset_only;
  offset_only.offset_ut = minmax.offset_ut;
  offset_only.radius_ut = minmax.average_ut;
  result.raw_residuals =
      ComputeResidualStats(SphereResiduals(samples_ut, offset_only), minmax.average_ut);
  result.minmax_residuals =
      ComputeResidualStats(SphereResiduals(samples_ut, minmax.AsCalibration()), minmax.average_ut);

  if (samples_ut.size() < kFewSamples) {
    result.warnings.push_back("only " + std::to_string(samples_ut.size()) +
                              " samples: a calibration from so few is fragile; record more");
  }
  const std::size_t repeats = CountRepeats(samples_ut);
  if (repeats > kRepeatWarningFraction * samples_ut.size()) {
    result.warnings.push_back(
        Format("%.0f %% of samples repeat an earlier reading exactly: the device rested, or the "
               "logger read faster than the sensor updates; those orientations weigh more",
               100.0 * repeats / samples_ut.size()));
  }
  if (options.field_ut > 0.0) {
    const double ratio = minmax.average_ut / options.field_ut;
    if (std::abs(ratio - 1.0) > 0.10) {
      result.warnings.push_back(Format(
          "the min/max radius %.3g µT is %.0f %% off --field_ut=%.4g µT: check the sensor chain "
          "(--sensitivity_ut, --input_scale) or the local field",
          minmax.average_ut, 100.0 * (ratio - 1.0), options.field_ut));
    }
  } else if (minmax.average_ut < kEarthFieldMinUt || minmax.average_ut > kEarthFieldMaxUt) {
    result.warnings.push_back(Format(
        "the min/max radius is %.4g µT, but Earth's field is 22-67 µT: if the input is not in "
        "µT, give --input_scale (µT per unit: 100 for gauss, 0.1 for mG) or the right --sensor",
        minmax.average_ut));
  }
  return result;
}

}  // namespace ironfit
