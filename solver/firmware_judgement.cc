#include "solver/firmware_judgement.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>

#include "solver/parallel_for.h"

namespace ironfit {
namespace {

int16_t ToInt16(double counts) {
  return static_cast<int16_t>(std::clamp(std::round(counts), -32768.0, 32767.0));
}

// The counts the firmware sees for a sample: ironfit's chain undone, less the offset registers
// (LIS2MDL; zero otherwise).
std::array<int16_t, 3> FirmwareCounts(const Eigen::Vector3d& m_ut,
                                      const Eigen::Vector3d& ut_per_count,
                                      const std::array<int16_t, 3>& offset_registers) {
  std::array<int16_t, 3> raw;
  for (int i = 0; i < 3; ++i) raw[i] = ToInt16(m_ut[i] / ut_per_count[i] - offset_registers[i]);
  return raw;
}

// The formula without its cast as a calibration of µT samples: out[i] = (m[i] − c·o[i])·d[i]
// with c the µT per count, o the offset in counts (the formula's, or the offset registers')
// and d = sensitivity·factor[i]·avg / (scale[i]·c).
Calibration AsCalibration(const FirmwareConstants& constants, const Eigen::Vector3d& ut_per_count,
                          const std::array<int16_t, 3>& offset_registers, double radius_ut) {
  Calibration calibration;
  Eigen::Vector3d diagonal;
  for (int i = 0; i < 3; ++i) {
    calibration.offset_ut[i] = (constants.offset[i] + offset_registers[i]) * ut_per_count[i];
    diagonal[i] = static_cast<double>(constants.sensitivity) * constants.factor[i] * constants.avg /
                  (constants.scale[i] * ut_per_count[i]);
  }
  calibration.soft_iron = diagonal.asDiagonal();
  calibration.radius_ut = radius_ut;
  return calibration;
}

// |formula output| − radius for both formulas, over the samples not excluded: one parallel
// pass with per-thread accumulators, no array of residuals (imu_calibration's statistics do the
// same, method_summaries.cc).
void FormulaResiduals(const std::vector<Eigen::Vector3d>& samples_ut,
                      const std::vector<uint8_t>& excluded, const FirmwareOptions& options,
                      const std::array<int16_t, 3>& offset_registers,
                      const std::array<FirmwareConstants, 2>& constants,
                      const std::array<double, 2>& radii, int threads,
                      std::array<ResidualStats, 2>* stats) {
  const bool skip = !excluded.empty();
  const std::size_t n = samples_ut.size();
  auto residual = [&](std::size_t i, int formula) {
    const std::array<int16_t, 3> out = ApplyFirmwareFormula(
        constants[formula], FirmwareCounts(samples_ut[i], options.ut_per_count, offset_registers));
    const double x = out[0], y = out[1], z = out[2];
    return std::sqrt(x * x + y * y + z * z) - radii[formula];
  };
  // The windows for the exact 95th percentile, from an even subsample.
  std::array<PercentileWindow, 2> windows;
  std::array<double, 2> shifts{};
  for (int formula = 0; formula < 2; ++formula) {
    std::vector<double> abs_residuals;
    const std::size_t stride = std::max<std::size_t>(1, n / kPercentileGuessSamples);
    for (std::size_t i = 0; i < n; i += stride) {
      if (!skip || !excluded[i]) abs_residuals.push_back(std::abs(residual(i, formula)));
    }
    shifts[formula] = residual(n / 2, formula);
    windows[formula] = GuessP95Window(std::move(abs_residuals));
  }
  const int workers = ParallelForThreads(n, threads);
  std::vector<std::array<ResidualAccumulator, 2>> partials(
      workers,
      {ResidualAccumulator(shifts[0], windows[0]), ResidualAccumulator(shifts[1], windows[1])});
  ParallelFor(n, threads, [&](int t, std::size_t begin, std::size_t end) {
    constexpr std::size_t kChunk = 256;
    double chunk[2][kChunk];
    for (std::size_t start = begin; start < end; start += kChunk) {
      std::size_t count = 0;
      for (std::size_t i = start; i < std::min(end, start + kChunk); ++i) {
        if (skip && excluded[i]) continue;
        chunk[0][count] = residual(i, 0);
        chunk[1][count] = residual(i, 1);
        ++count;
      }
      partials[t][0].Add(chunk[0], count);
      partials[t][1].Add(chunk[1], count);
    }
  });
  for (int formula = 0; formula < 2; ++formula) {
    for (int t = 1; t < workers; ++t) partials[0][formula].Merge(partials[t][formula]);
    if (partials[0][formula].Finish(radii[formula], &(*stats)[formula])) continue;
    std::vector<double> all;  // The window missed: the plain selection over all of them.
    for (std::size_t i = 0; i < n; ++i) {
      if (!skip || !excluded[i]) all.push_back(residual(i, formula));
    }
    (*stats)[formula].p95_abs_ut = AbsP95(all);
  }
}

}  // namespace

FirmwareJudgement JudgeFirmwareFormula(const FirmwareOptions& options,
                                       const std::vector<Eigen::Vector3d>& samples_ut,
                                       const std::vector<uint8_t>& excluded, const Calibration* fit,
                                       int threads) {
  CHECK(!samples_ut.empty());
  FirmwareJudgement judgement;
  judgement.variant = options.variant;
  // The extremes in counts, over every unsaturated sample, as the firmware's min/max has them.
  judgement.raw_min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  judgement.raw_max = -judgement.raw_min;
  for (const Eigen::Vector3d& m : samples_ut) {
    const Eigen::Vector3d raw = m.cwiseQuotient(options.ut_per_count).array().round();
    judgement.raw_min = judgement.raw_min.cwiseMin(raw);
    judgement.raw_max = judgement.raw_max.cwiseMax(raw);
  }
  if (options.variant == FirmwareVariant::kLis2mdl) {
    for (int i = 0; i < 3; ++i) {
      judgement.offset_registers[i] = ToInt16((judgement.raw_max[i] + judgement.raw_min[i]) / 2.0);
    }
  }
  // LIS2MDL's formula runs on counts after the chip subtracted the registers: its extremes
  // are those less the registers, and its offset is 0 (MakeFirmwareConstants).
  Eigen::Vector3d registers(judgement.offset_registers[0], judgement.offset_registers[1],
                            judgement.offset_registers[2]);
  FirmwareConstants& c = judgement.constants;
  c = MakeFirmwareConstants(options.variant, judgement.raw_min - registers,
                            judgement.raw_max - registers, options.asa, options.sensitivity);
  const double mean_factor = (double{c.factor[0]} + c.factor[1] + c.factor[2]) / 3.0;
  judgement.radius_ut = double{c.sensitivity} * c.avg * mean_factor;
  for (int i = 0; i < 3; ++i) {
    judgement.axis_radius_ut[i] = double{c.sensitivity} * c.factor[i] * c.avg;
  }
  judgement.avg_adjusted =
      (c.factor[0] * c.scale[0] + c.factor[1] * c.scale[1] + c.factor[2] * c.scale[2]) / 3;
  FirmwareConstants corrected = c;
  corrected.factor = {1.0f, 1.0f, 1.0f};
  corrected.avg = judgement.avg_adjusted;
  const double corrected_radius_ut = double{c.sensitivity} * judgement.avg_adjusted;

  judgement.as_calibration =
      AsCalibration(c, options.ut_per_count, judgement.offset_registers, judgement.radius_ut);
  const Calibration corrected_calibration = AsCalibration(
      corrected, options.ut_per_count, judgement.offset_registers, corrected_radius_ut);
  if (fit != nullptr) {
    judgement.vs_fit = CompareDirections(*fit, judgement.as_calibration);
    judgement.corrected_vs_fit = CompareDirections(*fit, corrected_calibration);
  }
  std::array<ResidualStats, 2> stats;
  FormulaResiduals(samples_ut, excluded, options, judgement.offset_registers, {c, corrected},
                   {judgement.radius_ut, corrected_radius_ut}, threads, &stats);
  judgement.residuals = stats[0];
  judgement.corrected_residuals = stats[1];
  return judgement;
}

}  // namespace ironfit
