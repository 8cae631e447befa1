#include "solver/rms_causes.h"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "solver/coverage.h"

namespace ironfit {
namespace {

// Noise is named a cause when the white part holds at least half the residual variance: then
// no better fit of these samples could pass a gate much below the noise.
constexpr double kNoiseShare = 0.5;

constexpr const char* kPrefix = "max_rms_percent fails, likely cause, ";

// The lag-1 autocorrelation of a series about its mean; 0 for a constant one.
double Lag1(const std::vector<double>& r) {
  double mean = 0.0;
  for (const double v : r) mean += v / static_cast<double>(r.size());
  double variance = 0.0, lagged = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    variance += (r[i] - mean) * (r[i] - mean);
    if (i + 1 < r.size()) lagged += (r[i] - mean) * (r[i + 1] - mean);
  }
  return variance > 0.0 ? lagged / variance : 0.0;
}

}  // namespace

ResidualSeries FitResidualSeries(const ImuCalibration& result,
                                 const std::vector<Eigen::Vector3d>& samples_ut) {
  ResidualSeries series;
  if (!result.fit_ok) return series;
  const Calibration& calibration = result.fit.calibration;
  const std::vector<uint8_t>& outlier = result.fit.outlier;
  std::vector<double> r;
  std::vector<int> cell;  // Of each residual's calibrated direction (coverage.h).
  r.reserve(samples_ut.size());
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    if (i < outlier.size() && outlier[i]) continue;
    const Eigen::Vector3d calibrated_ut = calibration.Apply(samples_ut[i]);
    if (!(calibrated_ut.squaredNorm() > 0.0)) continue;
    r.push_back(calibrated_ut.norm() - calibration.radius_ut);
    cell.push_back(CoverageCell(calibrated_ut));
  }
  if (r.size() < 3) return series;
  const double n = static_cast<double>(r.size());
  double square = 0.0, second = 0.0;
  std::array<double, kCoverageCells> cell_sum{};
  std::array<int, kCoverageCells> cell_count{};
  for (std::size_t i = 0; i < r.size(); ++i) {
    square += r[i] * r[i] / n;
    cell_sum[cell[i]] += r[i];
    ++cell_count[cell[i]];
    if (i >= 1 && i + 1 < r.size()) {
      const double d2 = r[i + 1] - 2.0 * r[i] + r[i - 1];
      second += d2 * d2;
    }
  }
  // What the direction does not explain: each residual less its cell's mean.
  std::vector<double> within(r.size());
  for (std::size_t i = 0; i < r.size(); ++i)
    within[i] = r[i] - cell_sum[cell[i]] / cell_count[cell[i]];
  series.samples = r.size();
  series.rms_ut = std::sqrt(square);
  series.white_noise_ut = std::sqrt(second / (n - 2.0) / 6.0);
  series.lag1 = Lag1(r);
  series.lag1_within_cells = Lag1(within);
  series.white_lag1_limit = 2.0 / std::sqrt(n);
  return series;
}

bool RmsGateFailed(const ImuCalibration& result) {
  if (!result.verdict) return false;
  for (const GateResult& gate : result.verdict->gates) {
    if (gate.gate == "max_rms_percent" && !gate.passed) return true;
  }
  return false;
}

std::vector<std::string> RmsGateCauses(const ResidualSeries& series,
                                       const std::string& chain_evidence,
                                       const std::string& mixed_evidence) {
  std::vector<std::string> causes;
  if (series.samples > 0 && series.rms_ut > 0.0) {
    const double share = std::pow(series.white_noise_ut / series.rms_ut, 2.0);
    // Residuals that alternate in sign (two sensors' rows interleaved) have large second
    // differences without being white: their lag-1 autocorrelation is far below white noise's.
    const bool not_anticorrelated = series.lag1 > -series.white_lag1_limit;
    if (share >= kNoiseShare && not_anticorrelated) {
      causes.push_back(fmt::format(
          "{}the sensor's noise: the residual rms {:.3g} µT is mostly the noise between "
          "consecutive samples, {:.3g} µT ({:.0f} % of the variance); average samples (a lower "
          "output rate or the chip's own averaging) or accept a higher --max_rms_percent",
          kPrefix, series.rms_ut, series.white_noise_ut, 100.0 * std::min(share, 1.0)));
    }
    if (series.lag1_within_cells > series.white_lag1_limit) {
      causes.push_back(fmt::format(
          "{}a nearby magnet or current, or a distortion the ellipsoid cannot follow: the "
          "residuals are correlated in time beyond what the direction explains (lag-1 "
          "autocorrelation {:.2f}, {:.2f} with each direction cell's mean removed, above "
          "{:.3f} = 2/√N for white noise over N = {} samples; a slowly turned device correlates "
          "a misfit too); record away from steel, magnets, motors and wires carrying current, "
          "with the same current as in use",
          kPrefix, series.lag1, series.lag1_within_cells, series.white_lag1_limit, series.samples));
    }
  }
  if (!chain_evidence.empty())
    causes.push_back(kPrefix + ("the wrong sensor chain: " + chain_evidence));
  if (!mixed_evidence.empty()) causes.push_back(kPrefix + ("two sensors mixed: " + mixed_evidence));
  if (causes.empty()) {
    causes.push_back(fmt::format(
        "max_rms_percent fails, and the data point to no one cause: the residuals are neither "
        "white noise ({:.3g} µT of {:.3g} µT rms) nor correlated in time beyond what the direction "
        "explains (lag-1 {:.2f} with each direction cell's mean removed, at most "
        "{:.3f} for white noise), and the radius and rows look like one sensor",
        series.white_noise_ut, series.rms_ut, series.lag1_within_cells, series.white_lag1_limit));
  }
  return causes;
}

}  // namespace ironfit
