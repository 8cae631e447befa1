#include "solver/method_summaries.h"

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "common/parallel_for.h"
#include "solver/vector_clones.h"

namespace ironfit {
namespace {

constexpr int kRaw = 0;
constexpr int kMinMax = 1;
constexpr int kFit = 2;
constexpr int kMethods = 3;
// Samples per chunk: the residuals of one chunk stay in L1 between the passes over them.
constexpr int kChunk = 256;
using ByMethod = double[kMethods][kChunk];  // Residuals of a chunk, by method.
using Cells = int[2][kChunk];               // Coverage cells of a chunk: min/max, fit.
static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "samples are read as x, y, z, x, ...");

// One thread's share: the accumulators of the three methods and the coverage counts of the two
// calibrations.
struct Partial {
  Partial(const std::array<double, kMethods>& shifts,
          const std::array<PercentileWindow, kMethods>& windows)
      : accumulators{ResidualAccumulator(shifts[kRaw], windows[kRaw]),
                     ResidualAccumulator(shifts[kMinMax], windows[kMinMax]),
                     ResidualAccumulator(shifts[kFit], windows[kFit])} {
    minmax_cells.fill(0);
    fit_cells.fill(0);
  }
  std::array<ResidualAccumulator, kMethods> accumulators;
  std::array<int, kCoverageCells> minmax_cells;
  std::array<int, kCoverageCells> fit_cells;
};

// A calibration as plain numbers in locals, which the vectoriser can keep in registers.
struct Affine {
  explicit Affine(const Calibration& c) : radius(c.radius_ut) {
    for (int i = 0; i < 3; ++i) {
      b[i] = c.offset_ut[i];
      for (int j = 0; j < 3; ++j) S[3 * i + j] = c.soft_iron(i, j);
    }
  }
  double b[3];
  double S[9];  // Row-major.
  double radius;
};

// |S·(m − b)| − R and the coverage cell of S·(m − b) (−1 at the centre), inline so that the
// chunk loop below vectorises.
inline double Residual(const double* m, const Affine& a, int* cell) {
  const double d0 = m[0] - a.b[0], d1 = m[1] - a.b[1], d2 = m[2] - a.b[2];
  const double c0 = a.S[0] * d0 + a.S[1] * d1 + a.S[2] * d2;
  const double c1 = a.S[3] * d0 + a.S[4] * d1 + a.S[5] * d2;
  const double c2 = a.S[6] * d0 + a.S[7] * d1 + a.S[8] * d2;
  const double norm = std::sqrt(c0 * c0 + c1 * c1 + c2 * c2);
  // Computed whatever the norm and then chosen, so that there is no branch to vectorise.
  const int computed = CoverageCell(c0, c1, c2, norm > 0.0 ? norm : 1.0);
  *cell = norm > 0.0 ? computed : -1;
  return norm - a.radius;
}

// The three residuals and the two cells of `count` samples at m_ut (x, y, z, x, ...), in a loop
// the compiler vectorises; the counting that cannot be vectorised comes after it.
IRONFIT_VECTOR_CLONES void ChunkResiduals(const double* __restrict m_ut, int count,
                                          const Affine& minmax, const Affine& fit,
                                          double* __restrict raw, double* __restrict by_minmax,
                                          double* __restrict by_fit, int* __restrict minmax_cell,
                                          int* __restrict fit_cell) {
#pragma omp simd
  for (int i = 0; i < count; ++i) {
    const double* m = m_ut + 3 * i;
    by_minmax[i] = Residual(m, minmax, &minmax_cell[i]);
    by_fit[i] = Residual(m, fit, &fit_cell[i]);
    const double d0 = m[0] - minmax.b[0], d1 = m[1] - minmax.b[1], d2 = m[2] - minmax.b[2];
    raw[i] = std::sqrt(d0 * d0 + d1 * d1 + d2 * d2) - minmax.radius;
  }
}

// The shifts of the one-pass variances: the residuals of one sample.
std::array<double, kMethods> Shifts(const std::vector<Eigen::Vector3d>& samples_ut,
                                    const Calibration& minmax, const Affine& minmax_affine,
                                    const Affine& fit_affine) {
  std::array<double, kMethods> shifts{};
  if (samples_ut.empty()) return shifts;
  int cell;
  const Eigen::Vector3d& m = samples_ut[samples_ut.size() / 2];
  shifts[kRaw] = (m - minmax.offset_ut).norm() - minmax.radius_ut;
  shifts[kMinMax] = Residual(m.data(), minmax_affine, &cell);
  shifts[kFit] = Residual(m.data(), fit_affine, &cell);
  return shifts;
}

// The pass over the used samples: Run(chunk) calls chunk(t, kept residuals by method, cells by
// method, count) for each chunk of them, on thread t. No array of all residuals is kept:
// writing and reading back one per method costs more than this whole pass.
struct ChunkPass {
  const std::vector<Eigen::Vector3d>& samples_ut;
  const std::vector<uint8_t>* excluded;  // Null or empty: none.
  const Affine& minmax_affine;
  const Affine& fit_affine;
  int threads;

  bool Skips() const { return excluded != nullptr && !excluded->empty(); }

  template <typename Chunk>
  void Run(Chunk chunk) const {
    const double* m_ut = reinterpret_cast<const double*>(samples_ut.data());
    const bool skip = Skips();
    ParallelFor(samples_ut.size(), threads, [&](int t, std::size_t begin, std::size_t end) {
      ByMethod by_method;
      Cells cells;
      const Affine minmax_copy = minmax_affine;  // On this thread's stack, for the vectoriser.
      const Affine fit_copy = fit_affine;
      for (std::size_t start = begin; start < end; start += kChunk) {
        int count = static_cast<int>(std::min<std::size_t>(kChunk, end - start));
        ChunkResiduals(m_ut + 3 * start, count, minmax_copy, fit_copy, by_method[kRaw],
                       by_method[kMinMax], by_method[kFit], cells[0], cells[1]);
        if (skip) {  // Close up over the excluded samples.
          int kept = 0;
          for (int i = 0; i < count; ++i) {
            if ((*excluded)[start + i]) continue;
            for (int method = 0; method < kMethods; ++method) {
              by_method[method][kept] = by_method[method][i];
            }
            cells[0][kept] = cells[0][i];
            cells[1][kept] = cells[1][i];
            ++kept;
          }
          count = kept;
        }
        chunk(t, by_method, cells, count);
      }
    });
  }
};

// Where each method's 95th percentile is expected, from an even subsample: the pass keeps the
// values in that window, so that the exact percentile needs no array of all residuals. The
// subsample is gathered first and goes through ChunkResiduals like the pass (one residual at a
// time, with its coverage cell, cost more than the pass itself).
std::array<PercentileWindow, kMethods> GuessWindows(const ChunkPass& pass) {
  static const std::vector<uint8_t> kNone;  // No sample excluded.
  const std::vector<Eigen::Vector3d> subsample =
      PercentileGuessSubsample(pass.samples_ut, pass.Skips() ? *pass.excluded : kNone);
  std::array<std::vector<double>, kMethods> abs_residuals;
  for (std::vector<double>& r : abs_residuals) r.resize(subsample.size());
  const double* m_ut = reinterpret_cast<const double*>(subsample.data());
  Cells cells;
  for (std::size_t start = 0; start < subsample.size(); start += kChunk) {
    const int count = static_cast<int>(std::min<std::size_t>(kChunk, subsample.size() - start));
    ChunkResiduals(m_ut + 3 * start, count, pass.minmax_affine, pass.fit_affine,
                   abs_residuals[kRaw].data() + start, abs_residuals[kMinMax].data() + start,
                   abs_residuals[kFit].data() + start, cells[0], cells[1]);
  }
  std::array<PercentileWindow, kMethods> windows;
  for (int method = 0; method < kMethods; ++method) {
    for (double& r : abs_residuals[method]) r = std::abs(r);
    windows[method] = GuessP95Window(std::move(abs_residuals[method]));
  }
  return windows;
}

// Every thread's share added into partials[0], which is returned.
const Partial& MergePartials(int methods, std::vector<Partial>* partials) {
  Partial& total = (*partials)[0];
  for (std::size_t t = 1; t < partials->size(); ++t) {
    const Partial& partial = (*partials)[t];
    for (int method = 0; method < methods; ++method) {
      total.accumulators[method].Merge(partial.accumulators[method]);
    }
    for (int cell = 0; cell < kCoverageCells; ++cell) {
      total.minmax_cells[cell] += partial.minmax_cells[cell];
      total.fit_cells[cell] += partial.fit_cells[cell];
    }
  }
  return total;
}

// The statistics of one method from its merged accumulator. When the window missed (a
// distribution unlike the subsample's): all residuals of this method once more, and the plain
// selection.
ResidualStats FinishStats(const ChunkPass& pass, const ResidualAccumulator& accumulator, int method,
                          double radius_ut) {
  ResidualStats stats;
  if (accumulator.Finish(radius_ut, &stats)) return stats;
  VLOG(1) << "the 95th percentile was outside its window: selecting among all residuals";
  const int workers = ParallelForThreads(pass.samples_ut.size(), pass.threads);
  std::vector<std::vector<double>> parts(workers);
  pass.Run([&](int t, const ByMethod& by_method, const Cells&, int count) {
    parts[t].insert(parts[t].end(), by_method[method], by_method[method] + count);
  });
  std::vector<double> all;
  all.reserve(accumulator.count());
  for (const std::vector<double>& part : parts) all.insert(all.end(), part.begin(), part.end());
  stats.p95_abs_ut = AbsP95(all);
  return stats;
}

}  // namespace

MethodSummaries SummarizeMethods(const std::vector<Eigen::Vector3d>& samples_ut,
                                 const Calibration& minmax, const Calibration* fit,
                                 const std::vector<uint8_t>* excluded, int threads) {
  const int methods = fit != nullptr ? kMethods : kFit;  // Raw and min/max, and the fit if any.
  const Affine minmax_affine(minmax);
  const Affine fit_affine(fit != nullptr ? *fit : minmax);
  const ChunkPass pass{samples_ut, excluded, minmax_affine, fit_affine, threads};
  const std::array<double, kMethods> shifts = Shifts(samples_ut, minmax, minmax_affine, fit_affine);
  const std::array<PercentileWindow, kMethods> windows = GuessWindows(pass);

  const int workers = ParallelForThreads(samples_ut.size(), threads);
  std::vector<Partial> partials(workers, Partial(shifts, windows));
  pass.Run([&](int t, const ByMethod& by_method, const Cells& cells, int count) {
    Partial& partial = partials[t];
    for (int method = 0; method < methods; ++method) {
      partial.accumulators[method].Add(by_method[method], count);
    }
    for (int i = 0; i < count; ++i) {
      if (cells[0][i] >= 0) ++partial.minmax_cells[cells[0][i]];
      if (cells[1][i] >= 0) ++partial.fit_cells[cells[1][i]];
    }
  });
  const Partial& total = MergePartials(methods, &partials);
  const std::array<double, kMethods> radii = {minmax.radius_ut, minmax.radius_ut,
                                              fit != nullptr ? fit->radius_ut : 0.0};
  std::array<ResidualStats, kMethods> stats;
  for (int method = 0; method < methods; ++method) {
    stats[method] = FinishStats(pass, total.accumulators[method], method, radii[method]);
  }

  MethodSummaries summaries;
  summaries.raw = stats[kRaw];
  summaries.minmax = stats[kMinMax];
  summaries.minmax_coverage = CoverageFromCounts(total.minmax_cells);
  if (fit != nullptr) {
    summaries.fit = stats[kFit];
    summaries.fit_coverage = CoverageFromCounts(total.fit_cells);
  }
  return summaries;
}

}  // namespace ironfit
