#include "solver/firmware_judgement.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/parallel_for.h"
#include "solver/vector_clones.h"

namespace ironfit {
namespace {

int16_t ToInt16(double counts) {
  return static_cast<int16_t>(std::clamp(std::round(counts), -32768.0, 32767.0));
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

// The two formulas (as found and corrected) for a chunk of samples, in a loop the compiler
// vectorises: the same float operations in the same order as ApplyFirmwareFormula, so the
// same outputs (tests/firmware_judgement_test.cc checks against it). Counts are recovered as
// floor(x + 0.5), which is round() for the near-integers that whole counts through the chain
// give, and vectorises.
struct FormulaChunkInput {
  double count_per_ut[3];
  double registers[3];
  float offset[2][3];
  float scale[2][3];
  float gain[2][3][3];  // sensitivity, factor, avg: multiplied in this order.
  double radius[2];
};

IRONFIT_VECTOR_CLONES void FormulaChunk(const double* __restrict m_ut, int n,
                                        const FormulaChunkInput& in, double* __restrict out0,
                                        double* __restrict out1) {
  // Written out per axis and formula, without inner loops, which GCC does not vectorise
  // across samples.
  const auto counts = [&](const double* m, int axis) {
    // × the reciprocal: the quotient is a whole count ± rounding, which floor(· + 0.5) absorbs.
    const double x = std::floor(m[axis] * in.count_per_ut[axis] - in.registers[axis] + 0.5);
    return static_cast<float>(std::min(32767.0, std::max(-32768.0, x)));
  };
  const auto out = [&](float raw, int f, int axis) {
    const float v = ((raw - in.offset[f][axis]) / in.scale[f][axis]) * in.gain[f][axis][0] *
                    in.gain[f][axis][1] * in.gain[f][axis][2];
    // The int16 cast, clamped as ApplyFirmwareFormula does (NaN → 0).
    const double cast = v != v ? 0.0f : std::min(32767.0f, std::max(-32768.0f, std::trunc(v)));
    return cast;
  };
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double* m = m_ut + 3 * i;
    const float x = counts(m, 0), y = counts(m, 1), z = counts(m, 2);
    const double x0 = out(x, 0, 0), y0 = out(y, 0, 1), z0 = out(z, 0, 2);
    const double x1 = out(x, 1, 0), y1 = out(y, 1, 1), z1 = out(z, 1, 2);
    out0[i] = std::sqrt(x0 * x0 + y0 * y0 + z0 * z0) - in.radius[0];
    out1[i] = std::sqrt(x1 * x1 + y1 * y1 + z1 * z1) - in.radius[1];
  }
}

// Both formulas' constants and radii in the layout of FormulaChunk.
FormulaChunkInput FormulaInput(const FirmwareOptions& options,
                               const std::array<int16_t, 3>& offset_registers,
                               const std::array<FirmwareConstants, 2>& constants,
                               const std::array<double, 2>& radii) {
  FormulaChunkInput in;
  for (int axis = 0; axis < 3; ++axis) {
    in.count_per_ut[axis] = 1.0 / options.ut_per_count[axis];
    in.registers[axis] = offset_registers[axis];
    for (int f = 0; f < 2; ++f) {
      in.offset[f][axis] = constants[f].offset[axis];
      in.scale[f][axis] = constants[f].scale[axis];
      in.gain[f][axis][0] = constants[f].sensitivity;
      in.gain[f][axis][1] = constants[f].factor[axis];
      in.gain[f][axis][2] = constants[f].avg;
    }
  }
  in.radius[0] = radii[0];
  in.radius[1] = radii[1];
  return in;
}

// The windows for the exact 95th percentile, from an even subsample of the samples not
// excluded, and the shifts of the one-pass variances (the residuals of one sample).
void GuessWindows(const std::vector<Eigen::Vector3d>& samples_ut,
                  const std::vector<uint8_t>& excluded, const FormulaChunkInput& in,
                  std::array<PercentileWindow, 2>* windows, std::array<double, 2>* shifts) {
  const std::size_t n = samples_ut.size();
  const double* m_ut = reinterpret_cast<const double*>(samples_ut.data());
  // The subsample gathered first, so that the formulas run over it in one vectorised call (one
  // call per sample was a third of the judgement's time).
  const std::vector<Eigen::Vector3d> subsample = PercentileGuessSubsample(samples_ut, excluded);
  std::array<std::vector<double>, 2> abs_residuals;
  for (std::vector<double>& r : abs_residuals) r.resize(subsample.size());
  const int count = static_cast<int>(subsample.size());
  FormulaChunk(reinterpret_cast<const double*>(subsample.data()), count, in,
               abs_residuals[0].data(), abs_residuals[1].data());
  for (std::vector<double>& r : abs_residuals) {
    for (double& x : r) x = std::abs(x);
  }
  FormulaChunk(m_ut + 3 * (n / 2), 1, in, &(*shifts)[0], &(*shifts)[1]);
  for (int f = 0; f < 2; ++f) (*windows)[f] = GuessP95Window(std::move(abs_residuals[f]));
}

// |formula output| − radius for both formulas, over the samples not excluded: one parallel
// pass with per-thread accumulators, no array of residuals (as method_summaries.cc).
void FormulaResiduals(const std::vector<Eigen::Vector3d>& samples_ut,
                      const std::vector<uint8_t>& excluded, const FirmwareOptions& options,
                      const std::array<int16_t, 3>& offset_registers,
                      const std::array<FirmwareConstants, 2>& constants,
                      const std::array<double, 2>& radii, int threads,
                      std::array<ResidualStats, 2>* stats) {
  const bool skip = !excluded.empty();
  const std::size_t n = samples_ut.size();
  const FormulaChunkInput in = FormulaInput(options, offset_registers, constants, radii);
  const double* m_ut = reinterpret_cast<const double*>(samples_ut.data());
  // Calls chunk(t, residuals of formula 0, of formula 1, count) over the used samples.
  constexpr int kChunk = 256;
  auto for_each_chunk = [&](auto chunk) {
    ParallelFor(n, threads, [&](int t, std::size_t begin, std::size_t end) {
      double r[2][kChunk];
      for (std::size_t start = begin; start < end; start += kChunk) {
        int count = static_cast<int>(std::min<std::size_t>(kChunk, end - start));
        FormulaChunk(m_ut + 3 * start, count, in, r[0], r[1]);
        if (skip) {
          int kept = 0;
          for (int i = 0; i < count; ++i) {
            if (excluded[start + i]) continue;
            r[0][kept] = r[0][i];
            r[1][kept] = r[1][i];
            ++kept;
          }
          count = kept;
        }
        chunk(t, r[0], r[1], count);
      }
    });
  };
  std::array<PercentileWindow, 2> windows;
  std::array<double, 2> shifts{};
  GuessWindows(samples_ut, excluded, in, &windows, &shifts);
  const int workers = ParallelForThreads(n, threads);
  std::vector<std::array<ResidualAccumulator, 2>> partials(
      workers,
      {ResidualAccumulator(shifts[0], windows[0]), ResidualAccumulator(shifts[1], windows[1])});
  for_each_chunk([&](int t, const double* r0, const double* r1, int count) {
    partials[t][0].Add(r0, count);
    partials[t][1].Add(r1, count);
  });
  for (int f = 0; f < 2; ++f) {
    for (int t = 1; t < workers; ++t) partials[0][f].Merge(partials[t][f]);
    if (partials[0][f].Finish(radii[f], &(*stats)[f])) continue;
    // The window missed: the plain selection over all of them.
    std::vector<std::vector<double>> parts(workers);
    for_each_chunk([&](int t, const double* r0, const double* r1, int count) {
      const double* r = f == 0 ? r0 : r1;
      parts[t].insert(parts[t].end(), r, r + count);
    });
    std::vector<double> all;
    for (const std::vector<double>& part : parts) all.insert(all.end(), part.begin(), part.end());
    (*stats)[f].p95_abs_ut = AbsP95(all);
  }
}

}  // namespace

FirmwareJudgement JudgeFirmwareFormula(const FirmwareOptions& options,
                                       const std::vector<Eigen::Vector3d>& samples_ut,
                                       const MinMaxCalibration& minmax,
                                       const std::vector<uint8_t>& excluded, const Calibration* fit,
                                       int threads) {
  CHECK(!samples_ut.empty());
  FirmwareJudgement judgement;
  judgement.variant = options.variant;
  // The extremes in counts, over every unsaturated sample, as the firmware's min/max has them:
  // min/max's own extremes through the chain (µT per count is positive), whole counts again.
  judgement.raw_min = minmax.min_ut.cwiseQuotient(options.ut_per_count).array().round();
  judgement.raw_max = minmax.max_ut.cwiseQuotient(options.ut_per_count).array().round();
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
