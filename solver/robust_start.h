// Where the full fit starts: the classic min/max formulas applied to extremes that a few gross
// values (an overflow sentinel, a byte-swapped axis, an all-zero row, a spike of many times the
// field) cannot own (docs/method.md, "The start").
//
// FindRobustStart iterates on an even subsample: a centre (first the per-axis median, then the
// centre of the extremes), the norm of every sample about it in the units of the current
// per-axis half ranges, their median and median absolute deviation; the samples whose norm is
// within a band about the median are kept, and the min/max formulas over the kept samples'
// trimmed extremes give the next centre and half ranges, until the kept set no longer changes.
// The rule that kept them (RobustStart::Keeps) then judges every sample.
//
// AlgebraicStart is the fallback where that start does not lead to a fit: a linear
// least-squares fit of the general quadric to the kept samples, iteratively reweighted (Cauchy
// weights of the algebraic residual), whose ellipsoid's extents along the sensor's axes are
// what the min/max formulas would see on a fully covered ellipsoid.
#ifndef IRONFIT_SOLVER_ROBUST_START_H_
#define IRONFIT_SOLVER_ROBUST_START_H_

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/status.h"
#include "solver/minmax.h"

namespace ironfit {

struct RobustStart {
  // The min/max formulas over the kept samples' trimmed extremes.
  MinMaxCalibration minmax;
  // The rule: a sample is kept when | |(m − offset)/scale| / median_norm − 1 | ≤ width.
  double median_norm = 1.0;
  double width = 0.75;
  // Of the subsample the start was found on: its size and how many it kept.
  std::size_t subsample = 0;
  std::size_t kept = 0;

  bool Keeps(const Eigen::Vector3d& m_ut) const {
    const double norm = (m_ut - minmax.offset_ut).cwiseQuotient(minmax.scale_ut).norm();
    return std::abs(norm / median_norm - 1.0) <= width;  // NaN is not kept.
  }
};

// Every (size/target)-th sample, at most target of them: the even subsample the fit's warm
// start, its checks and the start work on.
std::vector<Eigen::Vector3d> EvenSubsample(const std::vector<Eigen::Vector3d>& samples_ut,
                                           std::size_t target);

// At most target of the samples, spread over the file by the golden-ratio (Weyl) sequence, in
// file order. Not every k-th row: rows of two sensors interleaved, as some loggers write them,
// would give every k-th row of one sensor alone whenever k is even, and the robust fit would
// take the other for outliers.
std::vector<Eigen::Vector3d> ScatteredSubsample(const std::vector<Eigen::Vector3d>& samples,
                                                std::size_t target);

// The start from an even subsample of at most subsample_size of the samples. kUndetermined
// when no consistent kept set exists (fewer than half of the samples kept, or an axis without
// spread among them); the caller then starts from the classic min/max.
Status FindRobustStart(const std::vector<Eigen::Vector3d>& samples_ut, std::size_t subsample_size,
                       RobustStart* start);

// The samples that the coarse band (norm within 1 ± 0.75 of the median, in the units of the
// start's half ranges) keeps about `start`: what the checks before a fit should judge, so that
// gross values far from the field do not dominate them.
std::vector<Eigen::Vector3d> NearStart(const std::vector<Eigen::Vector3d>& samples_ut,
                                       const MinMaxCalibration& start);

// The kept samples, for what judges the samples rather than a fit (coverage when no fit).
std::vector<Eigen::Vector3d> KeptSamples(const std::vector<Eigen::Vector3d>& samples_ut,
                                         const RobustStart& start);

// The fallback start, from the samples `start` keeps in an even subsample of at most
// subsample_size. False when their quadric is not an ellipsoid (samples near a plane, a line).
bool AlgebraicStart(const std::vector<Eigen::Vector3d>& samples_ut, const RobustStart& start,
                    std::size_t subsample_size, MinMaxCalibration* algebraic);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_ROBUST_START_H_
