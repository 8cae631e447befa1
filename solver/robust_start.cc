// The robust start of robust_start.h: the band, the iteration, the trimmed extremes and the
// algebraic fallback. Written here rather than taken from a library: Ceres and Eigen offer the
// pieces (the eigen-solver below is Eigen's), not a robust ellipsoid start.
#include "solver/robust_start.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/robust_loss.h"
#include "solver/select_nth.h"
#include "solver/vector_clones.h"

namespace ironfit {
namespace {

// The band of kept norms, as a share of the median norm: kBandSigmas robust standard
// deviations of the norms, at least kMinWidth (a noiseless sphere would otherwise keep only
// itself, and a genuine ellipsoid's norms in the units of its half ranges vary by up to about
// ±15 % for axis ratios up to 1.3), at most kMaxWidth (the coarse band: a first centre, the
// per-axis median, can be off by half the radius on a partly covered sphere, and every gross
// value of interest lies beyond 1.75 radii: a spike of 5× the field, a −4096 sentinel at a
// field of a few hundred counts, a byte-swapped axis).
constexpr double kBandSigmas = 5.0;
constexpr double kMinWidth = 0.2;
constexpr double kMaxWidth = 0.75;
// The extremes are the (k+1)-th smallest and largest kept values, k = kTrimShare of them: a gross
// value inside the band cannot own one, and on a fully covered sphere (each coordinate uniform
// over its range, Archimedes) the half range shrinks by only 2·kTrimShare.
constexpr double kTrimShare = 0.001;
constexpr int kMaxIterations = 20;
constexpr double kSettled = 1e-3;
// Fewer kept samples than this share are not "a few gross values": no start is found.
constexpr double kMinKeptShare = 0.5;
constexpr int kReweightings = 10;

// |(m − offset) / scale| of samples[0..n) (x, y, z, x, …), in a loop that vectorises (the
// start computes them over every sample in each of its iterations).
IRONFIT_VECTOR_CLONES void NormsOf(const double* xyz, int n, const double* offset,
                                   const double* scale, double* norms) {
#pragma omp simd
  for (int i = 0; i < n; ++i) {
    const double x = (xyz[3 * i] - offset[0]) / scale[0];
    const double y = (xyz[3 * i + 1] - offset[1]) / scale[1];
    const double z = (xyz[3 * i + 2] - offset[2]) / scale[2];
    norms[i] = std::sqrt(x * x + y * y + z * z);
  }
}

std::vector<double> Norms(const std::vector<Eigen::Vector3d>& samples,
                          const Eigen::Vector3d& offset, const Eigen::Vector3d& scale) {
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "samples are read as x, y, z, …");
  std::vector<double> norms(samples.size());
  NormsOf(reinterpret_cast<const double*>(samples.data()), static_cast<int>(samples.size()),
          offset.data(), scale.data(), norms.data());
  return norms;
}

// The band about the median of the norms (adaptive: from their spread; else the coarse band),
// and which norms it keeps.
void Band(const std::vector<double>& norms, bool adaptive, RobustStart* start,
          std::vector<uint8_t>* kept) {
  start->median_norm = Median(norms);
  start->width = kMaxWidth;
  if (adaptive) {  // The spread only where it sets the width: it costs a second selection.
    const double spread = RobustSigmaAbout(start->median_norm, norms, 0) / start->median_norm;
    start->width = std::min(std::max(kBandSigmas * spread, kMinWidth), kMaxWidth);
  }
  kept->resize(norms.size());
  start->kept = 0;
  for (std::size_t i = 0; i < norms.size(); ++i) {
    (*kept)[i] = std::abs(norms[i] / start->median_norm - 1.0) <= start->width;
    start->kept += (*kept)[i];
  }
}

// The (trim+1)-th smallest and largest of the kept samples on each axis, for trim < kScanTrim
// (under 8,000 kept samples) in one pass that keeps the extremes so far: two selections over
// every value per axis and iteration were a fifth of the start's time. (Kept samples are
// finite: no band keeps a NaN or an infinite norm.)
constexpr std::size_t kScanTrim = 8;

void ScannedExtremes(const std::vector<Eigen::Vector3d>& samples, const std::vector<uint8_t>& kept,
                     std::size_t trim, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  double low[3][kScanTrim], high[3][kScanTrim];  // Ascending and descending, trim + 1 each.
  for (int axis = 0; axis < 3; ++axis) {
    std::fill(low[axis], low[axis] + trim + 1, std::numeric_limits<double>::infinity());
    std::fill(high[axis], high[axis] + trim + 1, -std::numeric_limits<double>::infinity());
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!kept[i]) continue;
    for (int axis = 0; axis < 3; ++axis) {
      const double x = samples[i][axis];
      if (x < low[axis][trim]) {
        std::size_t k = trim;
        for (; k > 0 && x < low[axis][k - 1]; --k) low[axis][k] = low[axis][k - 1];
        low[axis][k] = x;
      }
      if (x > high[axis][trim]) {
        std::size_t k = trim;
        for (; k > 0 && x > high[axis][k - 1]; --k) high[axis][k] = high[axis][k - 1];
        high[axis][k] = x;
      }
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    (*lo)[axis] = low[axis][trim];
    (*hi)[axis] = high[axis][trim];
  }
}

// The min/max formulas (ComputeMinMax, on the two corners) over the trimmed extremes of the
// kept samples.
Status TrimmedMinMax(const std::vector<Eigen::Vector3d>& samples, const std::vector<uint8_t>& kept,
                     std::size_t kept_count, MinMaxCalibration* minmax) {
  if (kept_count == 0) return Status::Undetermined("no samples kept for the start");
  const std::size_t trim = static_cast<std::size_t>(kTrimShare * kept_count);
  Eigen::Vector3d lo, hi;
  if (trim < kScanTrim) {
    ScannedExtremes(samples, kept, trim, &lo, &hi);
    return ComputeMinMax({lo, hi}, minmax);
  }
  std::vector<double> values;
  values.reserve(kept_count);
  for (int axis = 0; axis < 3; ++axis) {
    values.clear();
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (kept[i]) values.push_back(samples[i][axis]);
    }
    SelectTwo(values.begin(), values.begin() + trim, values.end() - 1 - trim, values.end());
    lo[axis] = values[trim];
    hi[axis] = values[values.size() - 1 - trim];
  }
  return ComputeMinMax({lo, hi}, minmax);
}

// The quadric xᵀAx + 2gᵀx + c = 0 of the smallest eigenvector of the weighted design, as the
// ellipsoid (x − centre)ᵀ E (x − centre) = 1; false when it is not one.
bool QuadricEllipsoid(const Eigen::Matrix<double, 10, 1>& v, Eigen::Vector3d* centre,
                      Eigen::Matrix3d* E) {
  Eigen::Matrix3d A;
  A << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  const Eigen::Vector3d g(v[6], v[7], v[8]);
  Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
  if (!lu.isInvertible()) return false;
  *centre = -lu.solve(g);
  const double k = centre->dot(A * *centre) - v[9];
  if (!(std::abs(k) > 0.0)) return false;
  *E = A / k;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(*E, Eigen::EigenvaluesOnly);
  return E->allFinite() && eigen.eigenvalues().minCoeff() > 0.0;
}

// One row of the quadric's design: x², y², z², 2xy, 2xz, 2yz, 2x, 2y, 2z, 1.
Eigen::Matrix<double, 10, 1> DesignRow(const Eigen::Vector3d& u) {
  Eigen::Matrix<double, 10, 1> d;
  d << u.x() * u.x(), u.y() * u.y(), u.z() * u.z(), 2 * u.x() * u.y(), 2 * u.x() * u.z(),
      2 * u.y() * u.z(), 2 * u.x(), 2 * u.y(), 2 * u.z(), 1.0;
  return d;
}

}  // namespace

std::vector<Eigen::Vector3d> EvenSubsample(const std::vector<Eigen::Vector3d>& samples_ut,
                                           std::size_t target) {
  if (samples_ut.size() <= target) return samples_ut;
  std::vector<Eigen::Vector3d> subsample;
  subsample.reserve(target);
  const double stride = static_cast<double>(samples_ut.size()) / target;
  for (std::size_t i = 0; i < target; ++i) {
    subsample.push_back(samples_ut[static_cast<std::size_t>(i * stride)]);
  }
  return subsample;
}

std::vector<Eigen::Vector3d> ScatteredSubsample(const std::vector<Eigen::Vector3d>& samples,
                                                std::size_t target) {
  if (samples.size() <= target) return samples;
  constexpr double kGoldenFraction = 0.61803398874989484820;  // (√5 − 1)/2
  std::vector<std::size_t> rows(target);
  for (std::size_t i = 0; i < target; ++i) {
    const double x = 0.5 + kGoldenFraction * static_cast<double>(i);
    const double position = x - std::floor(x);  // The fraction (fmod was a tenth of the stage).
    rows[i] = std::min(samples.size() - 1, static_cast<std::size_t>(position * samples.size()));
  }
  // Into file order, each row once: by marking them where the samples are few (sorting was a
  // twentieth of a 2,000-sample fit's robust stage), by sorting where a mark per sample would
  // cost more than the sort.
  if (samples.size() <= 16 * target) {
    std::vector<uint8_t> taken(samples.size(), 0);
    for (const std::size_t row : rows) taken[row] = 1;
    rows.clear();
    for (std::size_t row = 0; row < samples.size(); ++row) {
      if (taken[row]) rows.push_back(row);
    }
  } else {
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  }
  std::vector<Eigen::Vector3d> subsample;
  subsample.reserve(rows.size());
  for (const std::size_t row : rows) subsample.push_back(samples[row]);
  return subsample;
}

Status FindRobustStart(const std::vector<Eigen::Vector3d>& samples_ut, std::size_t subsample_size,
                       RobustStart* start) {
  const std::vector<Eigen::Vector3d> subsample = EvenSubsample(samples_ut, subsample_size);
  if (subsample.empty()) return Status::Undetermined("no samples for the start");
  RobustStart found;
  found.subsample = subsample.size();
  // The first centre: the per-axis median, which gross values in under half the samples
  // cannot move far; the first band the coarse one, in µT about it.
  Eigen::Vector3d median;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> values(subsample.size());
    for (std::size_t i = 0; i < subsample.size(); ++i) values[i] = subsample[i][axis];
    median[axis] = Median(std::move(values));
  }
  std::vector<uint8_t> kept, next;
  Band(Norms(subsample, median, Eigen::Vector3d::Ones()), false, &found, &kept);
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const MinMaxCalibration previous = found.minmax;
    const Status status = TrimmedMinMax(subsample, kept, found.kept, &found.minmax);
    if (!status.ok()) return status;
    Band(Norms(subsample, found.minmax.offset_ut, found.minmax.scale_ut), true, &found, &next);
    // Settled: the same kept set, or a start that moved by under kSettled of its half ranges
    // (a sample or two at the band's edge can keep swapping in and out).
    const double moved = ((found.minmax.offset_ut - previous.offset_ut).cwiseAbs() +
                          (found.minmax.scale_ut - previous.scale_ut).cwiseAbs())
                             .cwiseQuotient(found.minmax.scale_ut)
                             .maxCoeff();
    if (next == kept || (iteration > 0 && moved < kSettled)) break;
    kept.swap(next);
  }
  if (found.kept < kMinKeptShare * subsample.size()) {
    return Status::Undetermined("only " + std::to_string(found.kept) + " of " +
                                std::to_string(subsample.size()) +
                                " samples lie near the median field");
  }
  *start = found;
  return Status::Ok();
}

std::vector<Eigen::Vector3d> NearStart(const std::vector<Eigen::Vector3d>& samples_ut,
                                       const MinMaxCalibration& start) {
  if (samples_ut.empty()) return {};
  RobustStart band;
  std::vector<uint8_t> kept;
  Band(Norms(samples_ut, start.offset_ut, start.scale_ut), false, &band, &kept);
  std::vector<Eigen::Vector3d> near;
  near.reserve(band.kept);
  for (std::size_t i = 0; i < samples_ut.size(); ++i) {
    if (kept[i]) near.push_back(samples_ut[i]);
  }
  return near;
}

std::vector<Eigen::Vector3d> KeptSamples(const std::vector<Eigen::Vector3d>& samples_ut,
                                         const RobustStart& start) {
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(samples_ut.size());
  for (const Eigen::Vector3d& m : samples_ut) {
    if (start.Keeps(m)) kept.push_back(m);
  }
  return kept;
}

bool AlgebraicStart(const std::vector<Eigen::Vector3d>& samples_ut, const RobustStart& start,
                    std::size_t subsample_size, MinMaxCalibration* algebraic) {
  // About the start's centre in units of its radius, so that the design is well scaled.
  const double unit = start.minmax.average_ut;
  std::vector<Eigen::Vector3d> u;
  for (const Eigen::Vector3d& m : KeptSamples(EvenSubsample(samples_ut, subsample_size), start)) {
    u.push_back((m - start.minmax.offset_ut) / unit);
  }
  if (u.size() < 20) return false;
  std::vector<double> weights(u.size(), 1.0), residuals(u.size());
  Eigen::Vector3d centre;
  Eigen::Matrix3d E;
  for (int pass = 0; pass < kReweightings; ++pass) {
    Eigen::Matrix<double, 10, 10> scatter = Eigen::Matrix<double, 10, 10>::Zero();
    for (std::size_t i = 0; i < u.size(); ++i) {
      const Eigen::Matrix<double, 10, 1> d = DesignRow(u[i]);
      scatter.noalias() += weights[i] * d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 10, 10>> eigen(scatter);
    if (!QuadricEllipsoid(eigen.eigenvectors().col(0), &centre, &E)) return false;
    // Cauchy weights of the algebraic residual (about twice the relative distance to the
    // surface), at the scale of their robust standard deviation.
    for (std::size_t i = 0; i < u.size(); ++i) {
      residuals[i] = (u[i] - centre).dot(E * (u[i] - centre)) - 1.0;
    }
    const double scale = std::max(2.385 * RobustSigma(residuals, 10), 1e-12);
    for (std::size_t i = 0; i < u.size(); ++i) {
      weights[i] = 1.0 / (1.0 + (residuals[i] / scale) * (residuals[i] / scale));
    }
  }
  // The ellipsoid's extents along the sensor's axes: √((E⁻¹)_ii).
  const Eigen::Vector3d extent = E.inverse().diagonal().cwiseSqrt() * unit;
  const Eigen::Vector3d offset = start.minmax.offset_ut + centre * unit;
  if (!extent.allFinite() || !offset.allFinite()) return false;
  return ComputeMinMax({offset - extent, offset + extent}, algebraic).ok();
}

}  // namespace ironfit
