#include "io/calibration_json.h"

#include <cmath>
#include <cstddef>
#include <utility>

#include "solver/positive_definite.h"

namespace ironfit {
namespace {

using Json = nlohmann::ordered_json;

// An empty object with room for `members`. Why: ordered_json keeps an object's members in a
// vector of pair<const std::string, json>, whose move can throw (the key is copied), so each time
// the vector grows it deep-copies every member already in it, subtrees and all: for the objects
// built member by member below, that was a fifth of the calibration document's time.
Json ObjectWithRoom(std::size_t members) {
  Json object = Json::object();
  object.get_ref<Json::object_t&>().reserve(members);
  return object;
}

Json VectorToJson(const Eigen::Vector3d& v) { return Json::array({v[0], v[1], v[2]}); }

Json MatrixToJson(const Eigen::Matrix3d& m) {
  Json rows = Json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(Json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

Json SensorToJson(const SensorChain& chain) {
  Json sensor = ObjectWithRoom(8);
  sensor["model"] = SensorModelName(chain.model());
  if (chain.spec().has_asa) {
    sensor["asa"] = Json::array({chain.asa()[0], chain.asa()[1], chain.asa()[2]});
    sensor["adjustment"] = VectorToJson(chain.adjustment());
  }
  if (chain.model() == SensorModel::kAk8963) sensor["bits"] = chain.ak8963_bits();
  if (chain.spec().ranges_by_gauss) sensor["range_gauss"] = chain.range_gauss();
  if (chain.reads_counts()) {
    sensor["sensitivity_ut_per_lsb"] = chain.sensitivity_ut_per_lsb();
  } else {
    sensor["input_scale_ut_per_unit"] = chain.sensitivity_ut_per_lsb();
  }
  return sensor;
}

Json DirectionsToJson(const DirectionDifference& d) {
  return {{"max", d.max_deg}, {"rms", d.rms_deg}};
}

Json ErrorToJson(const CalibrationError& e) {
  return {{"offset_error_ut", VectorToJson(e.offset_error_ut)},
          {"offset_error_norm_ut", e.offset_error_ut.norm()},
          {"shape_error", e.shape_error},
          {"direction_error_deg", DirectionsToJson(e.direction)}};
}

Json FitToJson(const ImuCalibration& imu) {
  const EllipsoidFit& fit = imu.fit;
  Json entry = {{"model", EllipsoidModelName(fit.model)},
                {"offset_ut", VectorToJson(fit.calibration.offset_ut)},
                {"soft_iron", MatrixToJson(fit.calibration.soft_iron)},
                {"radius_ut", fit.calibration.radius_ut},
                {"residuals", ResidualStatsToJson(imu.fit_residuals)},
                {"offset_stddev_ut", VectorToJson(fit.offset_stddev_ut)},
                {"soft_iron_stddev", MatrixToJson(fit.soft_iron_stddev)},
                {"radius_stddev_ut", fit.radius_stddev_ut},
                {"direction_uncertainty_deg", DirectionsToJson(fit.direction_uncertainty)},
                {"converged", fit.converged},
                {"iterations", fit.iterations},
                {"residual_space",
                 fit.residual_space == ResidualSpace::kMeasurement ? "measurement" : "calibrated"},
                {"sigma_ut", fit.sigma_ut},
                {"loss", RobustLossName(fit.loss)},
                {"loss_scale_ut", fit.loss_scale_ut},
                {"conditioning", fit.conditioning},
                {"one_step", fit.one_step}};
  // The rule that made samples outliers, so that `ironfit apply` marks the same ones.
  Json rule = {
      {"calibration",
       {{"offset_ut", VectorToJson(fit.robust_calibration.offset_ut)},
        {"soft_iron", MatrixToJson(PositiveDefiniteForm(fit.robust_calibration.soft_iron))},
        {"radius_ut", fit.robust_calibration.radius_ut}}},
      {"residual_space", entry["residual_space"]}};
  if (std::isfinite(fit.outlier_threshold_ut)) {
    rule["threshold_ut"] = fit.outlier_threshold_ut;
  } else {
    rule["threshold_ut"] = nullptr;  // No robust stage: nothing is an outlier.
  }
  entry["outlier_rule"] = std::move(rule);
  if (imu.model_selection) {
    Json candidates = Json::array();
    for (const ModelCandidate& c : imu.model_selection->candidates) {
      candidates.push_back({{"model", EllipsoidModelName(c.model)},
                            {"determined", c.determined},
                            {"rss", c.rss},
                            {"p_value", c.p_value},
                            {"note", c.reason}});
    }
    entry["model_selection"] = {{"criterion", "likelihood ratio, reject below p = 0.001"},
                                {"reference", EllipsoidModelName(imu.model_selection->reference)},
                                {"candidates", std::move(candidates)}};
  }
  return entry;
}

Json FirmwareToJson(const FirmwareJudgement& f) {
  const FirmwareConstants& c = f.constants;
  const auto floats = [](const std::array<float, 3>& v) { return Json::array({v[0], v[1], v[2]}); };
  Json entry = {
      {"variant", f.variant == FirmwareVariant::kLis2mdl ? "lis2mdl" : "mpu9250"},
      {"formula", "(int16)((((float)raw - offset) / scale) * sensitivity * factor * avg)"},
      {"offset", floats(c.offset)},
      {"scale", floats(c.scale)},
      {"factor", floats(c.factor)},
      {"avg", c.avg},
      {"sensitivity", c.sensitivity},
      {"raw_min_counts", VectorToJson(f.raw_min)},
      {"raw_max_counts", VectorToJson(f.raw_max)}};
  if (f.variant == FirmwareVariant::kLis2mdl) {
    entry["offset_registers_counts"] =
        Json::array({f.offset_registers[0], f.offset_registers[1], f.offset_registers[2]});
  }
  entry["radius_ut"] = f.radius_ut;
  entry["axis_radius_ut"] = VectorToJson(f.axis_radius_ut);
  entry["residuals"] = ResidualStatsToJson(f.residuals);
  entry["vs_fit_direction_deg"] = DirectionsToJson(f.vs_fit);
  entry["corrected"] = {
      {"formula", "(int16)((((float)raw - offset) / scale) * sensitivity * avg_adjusted)"},
      {"avg_adjusted", f.avg_adjusted},
      {"residuals", ResidualStatsToJson(f.corrected_residuals)},
      {"vs_fit_direction_deg", DirectionsToJson(f.corrected_vs_fit)}};
  return entry;
}

Json CoverageToJson(const Coverage100& coverage) {
  return {{"fraction", coverage.fraction}, {"missing", coverage.missing}};
}

// docs/calibration-format.md, "alignment": Q maps calibrated-magnetometer coordinates to the
// accelerometer's; correction is Q·S, the whole matrix from m − offset_ut to the body.
Json AlignmentToJson(const ImuCalibration& imu) {
  const AccelAlignment& a = *imu.alignment;
  return {
      {"rotation", MatrixToJson(a.rotation)},
      {"angle_deg", a.angle_deg},
      {"rotation_stddev_deg", a.rotation_stddev_deg},
      {"dip_deg", a.dip_deg},
      {"dip_stddev_deg", a.dip_stddev_deg},
      {"samples_used", a.samples_used},
      {"samples_rejected", {{"accel", a.rejected_accel}, {"gyro", a.rejected_gyro}}},
      {"dip_spread_deg", {{"before", a.dip_spread_before_deg}, {"after", a.dip_spread_after_deg}}},
      {"heading_error_deg", a.heading_error_deg},
      {"correction", MatrixToJson(FullCorrection(imu))}};
}

Json ReferenceToJson(const FieldReference& r) {
  return {{"model", r.model},
          {"date", r.date},
          {"valid", r.valid},
          {"location", r.location},
          {"total_ut", r.total_ut},
          {"inclination_deg", r.inclination_deg},
          {"declination_deg", r.declination_deg}};
}

Json ImuToJson(const ImuCalibration& imu) {
  Json entry = ObjectWithRoom(20);
  entry["imu"] = imu.imu;
  entry["samples"] = {{"read", imu.samples.read},
                      {"used", imu.samples.used},
                      {"saturated", imu.samples.saturated},
                      {"outliers", imu.samples.outliers}};
  if (!imu.status.ok()) entry["error"] = imu.status.message();
  if (imu.minmax_ok) {
    const MinMaxCalibration& minmax = imu.minmax;
    const Calibration as_calibration = minmax.AsCalibration();
    entry["minmax"] = {{"offset_ut", VectorToJson(minmax.offset_ut)},
                       {"scale_ut", VectorToJson(minmax.scale_ut)},
                       {"average_ut", minmax.average_ut},
                       {"soft_iron", MatrixToJson(as_calibration.soft_iron)},
                       {"radius_ut", as_calibration.radius_ut},
                       {"min_ut", VectorToJson(minmax.min_ut)},
                       {"max_ut", VectorToJson(minmax.max_ut)},
                       {"residuals", ResidualStatsToJson(imu.minmax_residuals)},
                       {"coverage", CoverageToJson(imu.minmax_coverage)}};
    entry["raw"] = {{"residuals", ResidualStatsToJson(imu.raw_residuals)}};
  }
  if (imu.verdict) {
    entry["verdict"] = imu.verdict->pass ? "pass" : "fail";
    Json gates = Json::array();
    Json failed = Json::array();
    for (const GateResult& g : imu.verdict->gates) {
      Json gate = {{"gate", g.gate}, {"value", g.value}, {"limit", g.limit}, {"passed", g.passed}};
      if (!g.passed) failed.push_back(gate);
      gates.push_back(std::move(gate));
    }
    entry["failed_gates"] = std::move(failed);
    entry["gates"] = std::move(gates);
  }
  if (imu.firmware) entry["firmware"] = FirmwareToJson(*imu.firmware);
  if (imu.fit_ok) {
    entry["fit"] = FitToJson(imu);
    entry["comparison"] = {{"minmax_vs_fit_direction_deg", DirectionsToJson(imu.minmax_vs_fit)}};
  }
  if (imu.minmax_ok) entry["coverage"] = CoverageToJson(imu.coverage);
  if (imu.reference) entry["field_model"] = ReferenceToJson(*imu.reference);
  if (imu.alignment) {
    entry["alignment"] = AlignmentToJson(imu);
  } else if (!imu.alignment_status.ok()) {
    entry["alignment"] = {{"error", imu.alignment_status.message()}};
  }
  if (imu.minmax_truth_error || imu.fit_truth_error) {
    Json truth;
    if (imu.minmax_truth_error) truth["minmax"] = ErrorToJson(*imu.minmax_truth_error);
    if (imu.fit_truth_error) truth["fit"] = ErrorToJson(*imu.fit_truth_error);
    if (imu.alignment_truth_error_deg) {
      truth["alignment"] = {{"rotation_error_deg", *imu.alignment_truth_error_deg},
                            {"dip_error_deg", *imu.dip_truth_error_deg}};
    }
    entry["truth"] = std::move(truth);
  }
  entry["warnings"] = imu.warnings;
  return entry;
}

// How the samples were read (docs/calibration-format.md, 0.5.0): the reader, the unit its
// format declares, the rows skipped under --bad_rows=skip and the lines that are not samples.
Json SkippedRowsToJson(const CalibrationInput& input) {
  Json listed = Json::array();
  for (const SkippedRow& row : input.skipped_rows) {
    listed.push_back({{"line", row.line}, {"reason", row.reason}});
  }
  return listed;
}

void AddReadToJson(const CalibrationInput& input, Json* entry) {
  (*entry)["format"] = input.format;
  (*entry)["declared_ut_per_value"] =
      input.declared_ut_per_value > 0.0 ? Json(input.declared_ut_per_value) : Json(nullptr);
  (*entry)["skipped_rows"] = {{"count", input.skipped_row_count},
                              {"listed", SkippedRowsToJson(input)}};
  (*entry)["other_lines"] = input.other_lines;
  if (input.spacing_ut > 0.0) {  // Only then: files of runs without it are unchanged.
    (*entry)["spacing_ut"] = input.spacing_ut;
    (*entry)["spaced_out"] = input.spaced_out;
  }
}

}  // namespace

Json ResidualStatsToJson(const ResidualStats& stats) {
  return {{"rms_ut", stats.rms_ut},         {"mean_ut", stats.mean_ut},
          {"stddev_ut", stats.stddev_ut},   {"max_abs_ut", stats.max_abs_ut},
          {"p95_abs_ut", stats.p95_abs_ut}, {"rms_percent", stats.rms_percent}};
}

Json CalibrationToJson(const SensorChain& chain, const std::vector<ImuCalibration>& imus,
                       const CalibrationInput& input) {
  Json file = ObjectWithRoom(4);
  file["format"] = kCalibrationFormat;
  file["sensor"] = SensorToJson(chain);
  const auto name_or_null = [](const std::string& name) {
    return name.empty() ? Json(nullptr) : Json(name);
  };
  file["input"] = {{"source", input.source},
                   {"columns", input.columns},
                   {"imu_column", name_or_null(input.imu_column)},
                   {"overflow_column", name_or_null(input.overflow_column)}};
  AddReadToJson(input, &file["input"]);
  file["imus"] = Json::array();
  // Per IMU too, as docs/calibration-format.md has promised since 0.3: a row that could not be
  // read names no IMU, so each IMU lists the file's skipped rows.
  const Json skipped_rows = SkippedRowsToJson(input);
  for (const ImuCalibration& imu : imus) {
    file["imus"].push_back(ImuToJson(imu));
    file["imus"].back()["samples"]["skipped_rows"] = skipped_rows;
  }
  return file;
}

}  // namespace ironfit
