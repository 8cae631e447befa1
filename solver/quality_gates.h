// Quality gates: whether a calibration is good enough to ship, with every failed gate's
// measured value and limit. Shared by `ironfit fit` (exit 4 when one fails) and the service.
//
// Defaults for a device turned by hand, from the data of this project (README, "Quality
// gates"): each is a value a careful engineer would refuse to ship beyond.
#ifndef IRONFIT_SOLVER_QUALITY_GATES_H_
#define IRONFIT_SOLVER_QUALITY_GATES_H_

#include <string>
#include <vector>

#include "common/status.h"
#include "solver/imu_calibration.h"
#include "solver/verdict.h"

namespace ironfit {

// A limit of 0 turns its gate off (both bounds, for the field range).
struct QualityGates {
  // Residual rms after the fit, % of the radius: beyond 3 % (1.4 µT at 48 µT) the samples are
  // not on one ellipsoid — a moving magnet, a motor, a loose mount, or the wrong sensor chain.
  double max_rms_percent = 3.0;
  // Fraction of the 100 equal-area cells of directions hit: below half, the soft iron along
  // the unvisited directions rests on extrapolation.
  double min_coverage = 0.5;
  // The fit's own 1σ direction uncertainty, worst direction, degrees (what its covariance
  // leaves, not an error against a truth).
  double max_direction_error_deg = 0.5;
  // The field the sensor measures, µT: Earth's is 22–67 µT; outside 20–70 the sensitivity
  // or the sensor is wrong, or a magnet is near.
  double min_field_ut = 20.0;
  double max_field_ut = 70.0;
  // |offset|, µT: beyond 400 µT (eight Earth fields) the sensor sits next to a magnet and loses
  // a good part of its range (half of a QMC5883L's ±8 G); the largest of the bundled real
  // recordings has 237 µT.
  double max_offset_ut = 400.0;
  // With a field model's reference (--location): the measured field against the model's, % of
  // the model's. WMM2025's own error is 0.3 % (0.14 µT); one board recorded twice at one place
  // (the bundled QMC5883L recordings) measures 36.02 and 35.66 µT, 1 % apart, and a fit's own
  // 1σ of the field is under 0.2 %. What is left is the chip's sensitivity and the place, which
  // is what the gate is for: beyond 15 % the sensitivity, the unit or the place is wrong, or
  // steel nearby bends the field.
  double max_field_error_percent = 15.0;
  // With the reference and accelerometer values: the measured dip (solver/accel_alignment.h)
  // against the model's inclination, degrees. WMM2025's own 1σ inclination error is about 0.2°;
  // beyond 3° the field at the bench is not Earth's (a steel table, a building's frame), and a
  // heading taken there is off by as much.
  double max_dip_error_deg = 3.0;

  Status Check() const;
};

// Each gate's limit by its name: the flag's (the field range as its two bounds, min_field_ut
// and max_field_ut), which is also its key in the service's stored gates and in the library's
// options.
struct QualityGateName {
  const char* name;
  double QualityGates::*limit;
};
const std::vector<QualityGateName>& QualityGateNames();
// Sets the gate `name`; BadInput naming the known gates when there is none of that name.
Status SetQualityGate(const std::string& name, double limit, QualityGates* gates);

// The field the calibration says the sensor measures: the radius once S is scaled to
// det S = 1, whichever radius convention the fit used.
double MeasuredFieldUt(const Calibration& calibration);

// The verdict on a calibrated IMU (fit_ok); an IMU without a fit has no verdict (pass, no gates).
Verdict ApplyQualityGates(const ImuCalibration& imu, const QualityGates& gates);

}  // namespace ironfit

#endif  // IRONFIT_SOLVER_QUALITY_GATES_H_
