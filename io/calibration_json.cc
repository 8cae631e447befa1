#include "io/calibration_json.h"

namespace ironfit {
namespace {

using Json = nlohmann::ordered_json;

Json VectorToJson(const Eigen::Vector3d& v) { return Json::array({v[0], v[1], v[2]}); }

Json MatrixToJson(const Eigen::Matrix3d& m) {
  Json rows = Json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(Json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

Json SensorToJson(const SensorChain& chain) {
  Json sensor;
  sensor["model"] = SensorModelName(chain.model());
  if (chain.model() == SensorModel::kAk8963) {
    sensor["asa"] = Json::array({chain.asa()[0], chain.asa()[1], chain.asa()[2]});
    sensor["adjustment"] = VectorToJson(chain.adjustment());
    sensor["bits"] = chain.ak8963_bits();
  }
  if (chain.reads_counts()) {
    sensor["sensitivity_ut_per_lsb"] = chain.sensitivity_ut_per_lsb();
  } else {
    sensor["input_scale_ut_per_unit"] = chain.sensitivity_ut_per_lsb();
  }
  return sensor;
}

Json ImuToJson(const ImuCalibration& imu) {
  Json entry;
  entry["imu"] = imu.imu;
  entry["samples"] = {{"read", imu.samples.read},
                      {"used", imu.samples.used},
                      {"saturated", imu.samples.saturated},
                      {"outliers", imu.samples.outliers}};
  if (!imu.status.ok()) {
    entry["error"] = imu.status.message();
    entry["warnings"] = imu.warnings;
    return entry;
  }
  const MinMaxCalibration& minmax = imu.minmax;
  const Calibration as_calibration = minmax.AsCalibration();
  entry["minmax"] = {{"offset_ut", VectorToJson(minmax.offset_ut)},
                     {"scale_ut", VectorToJson(minmax.scale_ut)},
                     {"average_ut", minmax.average_ut},
                     {"soft_iron", MatrixToJson(as_calibration.soft_iron)},
                     {"radius_ut", as_calibration.radius_ut},
                     {"min_ut", VectorToJson(minmax.min_ut)},
                     {"max_ut", VectorToJson(minmax.max_ut)},
                     {"residuals", ResidualStatsToJson(imu.minmax_residuals)}};
  entry["raw"] = {{"residuals", ResidualStatsToJson(imu.raw_residuals)}};
  entry["warnings"] = imu.warnings;
  return entry;
}

}  // namespace

Json ResidualStatsToJson(const ResidualStats& stats) {
  return {{"rms_ut", stats.rms_ut},         {"mean_ut", stats.mean_ut},
          {"stddev_ut", stats.stddev_ut},   {"max_abs_ut", stats.max_abs_ut},
          {"p95_abs_ut", stats.p95_abs_ut}, {"rms_percent", stats.rms_percent}};
}

Json CalibrationToJson(const SensorChain& chain, const std::vector<ImuCalibration>& imus) {
  Json file;
  file["format"] = kCalibrationFormat;
  file["sensor"] = SensorToJson(chain);
  file["imus"] = Json::array();
  for (const ImuCalibration& imu : imus) file["imus"].push_back(ImuToJson(imu));
  return file;
}

}  // namespace ironfit
