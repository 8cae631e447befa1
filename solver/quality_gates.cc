#include "solver/quality_gates.h"

#include <Eigen/LU>
#include <cmath>

namespace ironfit {

const std::vector<QualityGateName>& QualityGateNames() {
  static const std::vector<QualityGateName> names = {
      {"max_rms_percent", &QualityGates::max_rms_percent},
      {"min_coverage", &QualityGates::min_coverage},
      {"max_direction_error_deg", &QualityGates::max_direction_error_deg},
      {"min_field_ut", &QualityGates::min_field_ut},
      {"max_field_ut", &QualityGates::max_field_ut},
      {"max_offset_ut", &QualityGates::max_offset_ut},
      {"max_field_error_percent", &QualityGates::max_field_error_percent},
      {"max_dip_error_deg", &QualityGates::max_dip_error_deg}};
  return names;
}

Status SetQualityGate(const std::string& name, double limit, QualityGates* gates) {
  std::string known;
  for (const QualityGateName& gate : QualityGateNames()) {
    if (name == gate.name) {
      gates->*gate.limit = limit;
      return Status::Ok();
    }
    known += (known.empty() ? "" : ", ") + std::string(gate.name);
  }
  return Status::BadInput("no quality gate is named '" + name + "' (the gates: " + known + ")");
}

Status QualityGates::Check() const {
  for (const double limit :
       {max_rms_percent, min_coverage, max_direction_error_deg, min_field_ut, max_field_ut,
        max_offset_ut, max_field_error_percent, max_dip_error_deg}) {
    if (!(limit >= 0.0) || !std::isfinite(limit)) {
      return Status::BadInput(
          "quality gate limits must be finite numbers ≥ 0 (0 turns a gate off)");
    }
  }
  if (min_coverage > 1.0) return Status::BadInput("--min_coverage is a fraction 0..1");
  if (max_field_ut > 0.0 && min_field_ut > max_field_ut) {
    return Status::BadInput("--field_range_ut: the low end is above the high end");
  }
  return Status::Ok();
}

double MeasuredFieldUt(const Calibration& calibration) {
  return calibration.radius_ut / std::cbrt(calibration.soft_iron.determinant());
}

Verdict ApplyQualityGates(const ImuCalibration& imu, const QualityGates& gates) {
  Verdict verdict;
  if (!imu.fit_ok) return verdict;
  const auto add = [&](const char* gate, double value, double limit, bool passed) {
    verdict.gates.push_back({gate, value, limit, passed});
    verdict.pass = verdict.pass && passed;
  };
  // Written so that a NaN value fails.
  if (gates.max_rms_percent > 0.0) {
    const double v = imu.fit_residuals.rms_percent;
    add("max_rms_percent", v, gates.max_rms_percent, v <= gates.max_rms_percent);
  }
  if (gates.min_coverage > 0.0) {
    const double v = imu.coverage.fraction;
    add("min_coverage", v, gates.min_coverage, v >= gates.min_coverage);
  }
  if (gates.max_direction_error_deg > 0.0) {
    const double v = imu.fit.direction_uncertainty.max_deg;
    add("max_direction_error_deg", v, gates.max_direction_error_deg,
        v <= gates.max_direction_error_deg);
  }
  if (gates.min_field_ut > 0.0 || gates.max_field_ut > 0.0) {
    const double v = MeasuredFieldUt(imu.fit.calibration);
    if (gates.min_field_ut > 0.0)
      add("min_field_ut", v, gates.min_field_ut, v >= gates.min_field_ut);
    if (gates.max_field_ut > 0.0)
      add("max_field_ut", v, gates.max_field_ut, v <= gates.max_field_ut);
  }
  if (gates.max_offset_ut > 0.0) {
    const double v = imu.fit.calibration.offset_ut.norm();
    add("max_offset_ut", v, gates.max_offset_ut, v <= gates.max_offset_ut);
  }
  if (imu.reference && gates.max_field_error_percent > 0.0) {
    const double model_ut = imu.reference->total_ut;
    const double v = std::abs(MeasuredFieldUt(imu.fit.calibration) - model_ut) / model_ut * 100.0;
    add("max_field_error_percent", v, gates.max_field_error_percent,
        v <= gates.max_field_error_percent);
  }
  if (imu.reference && imu.alignment && gates.max_dip_error_deg > 0.0) {
    const double v = std::abs(imu.alignment->dip_deg - imu.reference->inclination_deg);
    add("max_dip_error_deg", v, gates.max_dip_error_deg, v <= gates.max_dip_error_deg);
  }
  return verdict;
}

}  // namespace ironfit
