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

std::vector<Eigen::Vector3d> Calibrated(const std::vector<Eigen::Vector3d>& samples,
                                        const Calibration& calibration,
                                        const std::vector<uint8_t>* outlier) {
  std::vector<Eigen::Vector3d> calibrated;
  calibrated.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (outlier == nullptr || outlier->empty() || !(*outlier)[i]) {
      calibrated.push_back(calibration.Apply(samples[i]));
    }
  }
  return calibrated;
}

ResidualStats StatsOf(const std::vector<Eigen::Vector3d>& calibrated, double radius) {
  std::vector<double> residuals;
  residuals.reserve(calibrated.size());
  for (const Eigen::Vector3d& c : calibrated) residuals.push_back(c.norm() - radius);
  return ComputeResidualStats(residuals, radius);
}

void AddFitWarnings(const CalibrateOptions& options, ImuCalibration* result) {
  const EllipsoidFit& fit = result->fit;
  if (result->coverage.fraction < 0.5) {
    result->warnings.push_back(
        Format("the samples cover only %.0f %% of the sphere of "
               "directions: the soft iron is poorly determined",
               100.0 * result->coverage.fraction));
  }
  for (const std::string& missing : result->coverage.missing) result->warnings.push_back(missing);
  if (fit.direction_uncertainty.max_deg > options.warn_direction_uncertainty_deg) {
    result->warnings.push_back(
        Format("the fit's own uncertainty leaves directions uncertain by up to %.2f° (1σ): record "
               "more samples over more orientations",
               fit.direction_uncertainty.max_deg));
  }
  if (fit.outliers > 0.05 * result->samples.read) {
    result->warnings.push_back(
        Format("%.0f samples (%.1f %%) were rejected as outliers: check "
               "for a nearby motor, magnet or a loose connection",
               fit.outliers, 100.0 * fit.outliers / result->samples.read));
  }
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
  result.minmax_ok = true;

  const MinMaxCalibration& minmax = result.minmax;
  const Calibration minmax_calibration = minmax.AsCalibration();
  Calibration offset_only;
  offset_only.offset_ut = minmax.offset_ut;
  offset_only.radius_ut = minmax.average_ut;
  result.raw_residuals =
      ComputeResidualStats(SphereResiduals(samples_ut, offset_only), minmax.average_ut);
  const std::vector<Eigen::Vector3d> minmax_calibrated =
      Calibrated(samples_ut, minmax_calibration, nullptr);
  result.minmax_residuals = StatsOf(minmax_calibrated, minmax.average_ut);
  result.minmax_coverage = ComputeCoverage(minmax_calibrated);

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
  const double field_ut = options.fit.field_ut;
  if (field_ut > 0.0) {
    const double ratio = minmax.average_ut / field_ut;
    if (std::abs(ratio - 1.0) > 0.10) {
      result.warnings.push_back(Format(
          "the min/max radius %.3g µT is %.0f %% off --field_ut=%.4g µT: check the sensor chain "
          "(--sensitivity_ut, --input_scale) or the local field",
          minmax.average_ut, 100.0 * (ratio - 1.0), field_ut));
    }
  } else if (minmax.average_ut < kEarthFieldMinUt || minmax.average_ut > kEarthFieldMaxUt) {
    result.warnings.push_back(Format(
        "the min/max radius is %.4g µT, but Earth's field is 22-67 µT: if the input is not in "
        "µT, give --input_scale (µT per unit: 100 for gauss, 0.1 for mG) or the right --sensor",
        minmax.average_ut));
  }
  if (options.truth) result.minmax_truth_error = CompareToTruth(*options.truth, minmax_calibration);

  // The full fit.
  Status fit_status;
  if (options.auto_model) {
    ModelSelection selection;
    fit_status = FitAutoModel(samples_ut, minmax, options.fit, &result.fit, &selection);
    result.model_selection = selection;
  } else {
    fit_status = FitEllipsoid(samples_ut, minmax, options.fit, &result.fit);
  }
  if (!fit_status.ok()) {
    result.status = fit_status;
    result.coverage = result.minmax_coverage;
    for (const std::string& missing : result.coverage.missing) result.warnings.push_back(missing);
    return result;
  }
  result.fit_ok = true;
  const EllipsoidFit& fit = result.fit;
  result.samples.used = fit.used;
  result.samples.outliers = fit.outliers;
  const std::vector<Eigen::Vector3d> fit_calibrated =
      Calibrated(samples_ut, fit.calibration, &fit.outlier);
  result.fit_residuals = StatsOf(fit_calibrated, fit.calibration.radius_ut);
  result.coverage = ComputeCoverage(fit_calibrated);
  result.minmax_vs_fit = CompareDirections(fit.calibration, minmax_calibration);
  if (options.truth) result.fit_truth_error = CompareToTruth(*options.truth, fit.calibration);
  AddFitWarnings(options, &result);
  return result;
}

}  // namespace ironfit
