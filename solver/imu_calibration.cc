#include "solver/imu_calibration.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/parallel_for.h"
#include "solver/stage_timer.h"

namespace ironfit {
namespace {

// Earth's field at the surface spans about 22..67 µT; a radius far outside suggests the input
// unit is not µT.
constexpr double kEarthFieldMinUt = 15.0;
constexpr double kEarthFieldMaxUt = 100.0;
// Above this share of consecutive exact repeats, the logger sampled faster than the sensor.
constexpr double kRepeatWarningFraction = 0.2;
constexpr std::size_t kFewSamples = 100;
constexpr double kMaxFieldUt = 1e8;

std::string Format(const char* format, double a, double b = 0, double c = 0) {
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer), format, a, b, c);
  return buffer;
}

// Samples equal to the one before: a logger that reads faster than the sensor updates.
std::size_t CountRepeats(const std::vector<Eigen::Vector3d>& samples) {
  std::size_t repeats = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) repeats += samples[i] == samples[i - 1];
  return repeats;
}

struct Summary {
  ResidualStats stats;
  Coverage100 coverage;
};

// Residual statistics and coverage of the samples under a calibration, skipping outliers, in
// one parallel pass without a copy of the calibrated samples.
// scratch holds the residuals; passed in so that its pages are touched once for all methods.
// With offset_only not null, also the residuals |m − b| − R of the same offset and radius
// without the soft iron, of the same samples, in the same pass.
Summary Summarize(const std::vector<Eigen::Vector3d>& samples, const Calibration& calibration,
                  const std::vector<uint8_t>* outlier, int threads, std::vector<double>* scratch,
                  std::vector<double>* offset_only = nullptr) {
  const bool skip = outlier != nullptr && !outlier->empty();
  if (offset_only != nullptr) offset_only->resize(samples.size());
  const int workers = ParallelForThreads(samples.size(), threads);
  // Each range writes its kept residuals to the front of its own stretch, then the stretches
  // are closed up: no mask and no second array over all samples.
  std::vector<double>& residuals = *scratch;
  residuals.resize(samples.size());
  std::vector<std::size_t> kept(workers, 0);
  std::vector<std::size_t> first(workers, 0);
  std::vector<std::array<int, kCoverageCells>> counts(workers);
  for (auto& c : counts) c.fill(0);
  ParallelFor(samples.size(), threads, [&](int t, std::size_t begin, std::size_t end) {
    first[t] = begin;
    std::size_t k = begin;
    // In chunks: the arithmetic in a loop the compiler vectorises, the counting after it.
    constexpr int kChunk = 256;
    double residual[kChunk];
    double plain[kChunk];
    int cell[kChunk];
    const Eigen::Matrix3d& S = calibration.soft_iron;
    const Eigen::Vector3d& b = calibration.offset_ut;
    for (std::size_t start = begin; start < end; start += kChunk) {
      const int n = static_cast<int>(std::min<std::size_t>(kChunk, end - start));
#pragma omp simd
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d& m = samples[start + i];
        const double d0 = m[0] - b[0], d1 = m[1] - b[1], d2 = m[2] - b[2];
        const double c0 = S(0, 0) * d0 + S(0, 1) * d1 + S(0, 2) * d2;
        const double c1 = S(1, 0) * d0 + S(1, 1) * d1 + S(1, 2) * d2;
        const double c2 = S(2, 0) * d0 + S(2, 1) * d1 + S(2, 2) * d2;
        const double norm = std::sqrt(c0 * c0 + c1 * c1 + c2 * c2);
        residual[i] = norm - calibration.radius_ut;
        cell[i] = norm > 0.0 ? CoverageCell(c0, c1, c2, norm) : -1;
        plain[i] = std::sqrt(d0 * d0 + d1 * d1 + d2 * d2) - calibration.radius_ut;
      }
      for (int i = 0; i < n; ++i) {
        if (skip && (*outlier)[start + i]) continue;
        if (offset_only != nullptr) (*offset_only)[k] = plain[i];
        residuals[k++] = residual[i];
        if (cell[i] >= 0) ++counts[t][cell[i]];
      }
    }
    kept[t] = k - begin;
  });
  std::size_t size = kept[0];
  for (int t = 1; t < workers; ++t) {
    if (first[t] != size) {  // Close up over the outliers left out before this range.
      std::move(residuals.begin() + first[t], residuals.begin() + first[t] + kept[t],
                residuals.begin() + size);
      if (offset_only != nullptr) {
        std::move(offset_only->begin() + first[t], offset_only->begin() + first[t] + kept[t],
                  offset_only->begin() + size);
      }
    }
    size += kept[t];
  }
  residuals.resize(size);
  if (offset_only != nullptr) offset_only->resize(size);
  std::array<int, kCoverageCells> total{};
  for (const auto& c : counts) {
    for (int cell = 0; cell < kCoverageCells; ++cell) total[cell] += c[cell];
  }
  return {ComputeResidualStats(residuals, calibration.radius_ut, threads),
          CoverageFromCounts(total)};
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
  // No magnetometer reads 100 T; beyond that the unit is wrong, and squares would overflow.
  for (const Eigen::Vector3d& m : samples_ut) {
    if (!(m.cwiseAbs().maxCoeff() <= kMaxFieldUt)) {
      result.status = Status::BadInput(
          Format("a sample reads %.3g µT, beyond any magnetometer (limit %.0g µT): check "
                 "--input_scale, --sensitivity_ut or --sensor",
                 m.cwiseAbs().maxCoeff(), kMaxFieldUt));
      return result;
    }
  }
  if (samples_ut.size() < options.min_samples) {
    result.status = Status::Undetermined(
        "only " + std::to_string(samples_ut.size()) + " usable samples" +
        (counts.saturated ? " (" + std::to_string(counts.saturated) + " saturated)" : "") +
        "; at least " + std::to_string(options.min_samples) +
        " are needed: record while turning the device through all orientations");
    return result;
  }
  StageTimer timer("CalibrateImu");
  result.status = ComputeMinMax(samples_ut, &result.minmax);
  timer.Stage("min/max");
  if (!result.status.ok()) return result;
  result.minmax_ok = true;

  const MinMaxCalibration& minmax = result.minmax;
  const Calibration minmax_calibration = minmax.AsCalibration();
  const int threads = options.fit.num_threads;

  if (samples_ut.size() < kFewSamples) {
    result.warnings.push_back("only " + std::to_string(samples_ut.size()) +
                              " samples: a calibration from so few is fragile; record more");
  }
  const std::size_t repeats = CountRepeats(samples_ut);
  if (repeats > kRepeatWarningFraction * samples_ut.size()) {
    result.warnings.push_back(
        Format("%.0f %% of samples repeat the previous reading exactly: the logger reads faster "
               "than the sensor updates, so the orientations it lingers on weigh more",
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

  timer.Stage("warnings");
  // The full fit.
  Status fit_status;
  if (options.auto_model) {
    ModelSelection selection;
    fit_status = FitAutoModel(samples_ut, minmax, options.fit, &result.fit, &selection);
    result.model_selection = selection;
  } else {
    fit_status = FitEllipsoid(samples_ut, minmax, options.fit, &result.fit);
  }
  // Residuals of min/max and of the raw cloud, over the samples used: without the fit's
  // outliers when there is a fit (interface.md), all unsaturated samples otherwise.
  const std::vector<uint8_t>* used_mask = fit_status.ok() ? &result.fit.outlier : nullptr;
  std::vector<double> scratch;
  std::vector<double> offset_only_residuals;
  const Summary minmax_summary = Summarize(samples_ut, minmax_calibration, used_mask, threads,
                                           &scratch, &offset_only_residuals);
  result.minmax_residuals = minmax_summary.stats;
  result.minmax_coverage = minmax_summary.coverage;
  result.raw_residuals = ComputeResidualStats(offset_only_residuals, minmax.average_ut, threads);
  offset_only_residuals = std::vector<double>();
  timer.Stage("raw and min/max residuals, coverage");
  if (!fit_status.ok()) {
    result.status = fit_status;
    result.coverage = result.minmax_coverage;
    for (const std::string& missing : result.coverage.missing) result.warnings.push_back(missing);
    return result;
  }
  timer.Stage("fit");
  result.fit_ok = true;
  const EllipsoidFit& fit = result.fit;
  result.samples.used = fit.used;
  result.samples.outliers = fit.outliers;
  const Summary fit_summary =
      Summarize(samples_ut, fit.calibration, &fit.outlier, threads, &scratch);
  result.fit_residuals = fit_summary.stats;
  result.coverage = fit_summary.coverage;
  result.minmax_vs_fit = CompareDirections(fit.calibration, minmax_calibration);
  if (options.truth) result.fit_truth_error = CompareToTruth(*options.truth, fit.calibration);
  timer.Stage("fit residuals, coverage, comparison");
  AddFitWarnings(options, &result);
  return result;
}

}  // namespace ironfit
