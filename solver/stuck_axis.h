// A stuck axis: one axis of the magnetometer reports the same register value in many samples in
// which the other two axes move (a frozen data register, an I2C read that returns a latched
// byte pair). Those samples are wrong on that axis, but where the stuck value lies inside the
// field's range their residual from the ellipsoid can be within the noise: the robust fit
// cannot tell them from good samples, and on a noisy recording they bias it. They are found
// here, before the fit, and left out of it as outliers (docs/method.md, "Outliers").
//
// The rule, per axis (samples in file order need not be consecutive: a frozen register makes a
// run, an intermittent latched read scatters them; both pile up on one value):
//  1. An exact value is over-represented: it occurs k ≥ 3 times where none of the 4 nearest
//     other values of that axis seen more than once (2 below, 2 above; λ = 1 without any)
//     occurs more than λ times, and the Poisson tail
//     P(X ≥ k | λ) is below 1e-3 over all the values tested (a Chernoff bound, so the test errs
//     toward not flagging), both counts divided by the axis's mean run length of one value in file
//     order (samples come in runs where the logger outpaces the sensor or a filter smooths: the
//     independent events are runs, not samples). Why: the projection of a turned field onto one
//     axis has a smooth histogram (flat for an evenly covered sphere, Archimedes), so neighbouring
//     values estimate how often a value occurs naturally, including near the axis's extremes where
//     the device lingers and a quantised axis repeats, and at a peak of the histogram (the largest
//     neighbour, not their median, so that a smooth peak is not a spike); 1e-3 keeps the chance of
//     flagging a clean recording at about one in a thousand.
//  1b. Or: a value is held by k ≥ 3 glitches, samples off the midpoint of their two neighbours in
//     file order on that axis alone (by more than 10 noise steps and 5 times that axis's 90th
//     percentile of the offset), where P(X ≥ k) for X Poisson with mean (its count × the axis's
//     glitch rate) is below 1e-3 over all glitch values. Why: a latched read scattered over a
//     recording too short for rule 1 (6 of 1139 samples against a natural count of 3) breaks the
//     path of the turn at each of its samples, which a turn itself never does on one axis alone;
//     a recording not in time order has glitches everywhere, a high rate, and finds nothing.
//  2. The other two axes move in those samples: half the range of the middle 80 % of at least
//     one of them among those samples exceeds 10 times its own noise step (the median absolute
//     difference between consecutive samples, at least the axis's resolution and at most 10
//     resolutions, for samples not in time order). Why: a stationary device repeats a value on
//     every axis, and its other axes then vary by no more than their noise; a stuck axis
//     during a turn sees the others sweep a circle of the field's size, hundreds of noise steps.
//  3. The value lies strictly between the axis's 5th and 95th percentiles. Why: only there can
//     a wrong value stay within the noise of the ellipsoid; beyond, the fit's residual makes
//     it an outlier anyway, and a fixed value far outside (an overflow sentinel such as the
//     HMC5883L's −4096) is a gross value of its own kind, not a stuck axis.
// Every sample with that value on that axis is flagged. About `expected` of them hold it naturally
// (rule 1: the neighbours' mean count; rule 1b: the mean count of the 2 grid values on each side,
// those never seen included, and at most the samples that are not glitches); once a fit without any
// of them exists, GiveBackNatural returns that many of them, those nearest its ellipsoid, to the
// fit, so that the outlier count is the stuck samples' alone; the stuck samples it returns by
// mistake are those within the noise of the ellipsoid, which do not bias the fit.
//
// Cost: one pass per axis to count values by open addressing (equal_values.h), a sort of the
// values seen more than once, one pass for the noise steps (a selection), one for the glitches and
// one to mark: linear in the samples. Where a value is stuck, CalibrateImu fits twice (before and
// after GiveBackNatural).
#ifndef IRONFIT_SOLVER_STUCK_AXIS_H_
#define IRONFIT_SOLVER_STUCK_AXIS_H_

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/calibration.h"

namespace ironfit {

struct StuckAxisValue {
  int axis = 0;           // 0 x, 1 y, 2 z.
  double value_ut = 0;    // The repeated value.
  std::size_t count = 0;  // Samples holding it.
  double expected = 0;    // The mean count of its 4 neighbouring values: how often it would occur.
};

struct StuckAxisSamples {
  std::vector<StuckAxisValue> values;
  std::vector<uint8_t> stuck;  // Per sample, in input order: 1 if flagged.
  std::size_t count = 0;       // Samples flagged.
};

// The samples that rule flags (none when no value passes both tests).
StuckAxisSamples FindStuckAxisSamples(const std::vector<Eigen::Vector3d>& samples_ut);

// Unflags, for each stuck value, the round(expected) flagged samples whose calibrated norm under
// `calibration` is nearest its radius_ut (see the rule above).
void GiveBackNatural(const std::vector<Eigen::Vector3d>& samples_ut, const Calibration& calibration,
                     StuckAxisSamples* stuck);

// The samples that `stuck` does not flag, in input order.
std::vector<Eigen::Vector3d> WithoutStuck(const std::vector<Eigen::Vector3d>& samples_ut,
                                          const StuckAxisSamples& stuck);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_STUCK_AXIS_H_
