#include "io/truth_json.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/calibration_json.h"

namespace ironfit {

bool JsonToVector3(const nlohmann::json& value, Eigen::Vector3d* vector) {
  if (!value.is_array() || value.size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (!value[i].is_number()) return false;
    (*vector)[i] = value[i].get<double>();
  }
  return vector->allFinite();
}

bool JsonToMatrix3(const nlohmann::json& value, Eigen::Matrix3d* matrix) {
  if (!value.is_array() || value.size() != 3) return false;
  for (int r = 0; r < 3; ++r) {
    Eigen::Vector3d row;
    if (!JsonToVector3(value[r], &row)) return false;
    matrix->row(r) = row.transpose();
  }
  return true;
}

Status ParseTruthJson(const std::string& text, const std::string& source, Calibration* truth) {
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& error) {  // Also a number beyond a double.
    return Status::BadInput(source + ": not JSON: " + error.what());
  }
  if (!document.is_object()) return Status::BadInput(source + ": not a JSON object");
  Calibration result;
  if (!document.contains("offset_ut") || !JsonToVector3(document["offset_ut"], &result.offset_ut)) {
    return Status::BadInput(source + ": \"offset_ut\" must be an array of 3 numbers");
  }
  if (!document.contains("soft_iron") || !JsonToMatrix3(document["soft_iron"], &result.soft_iron)) {
    return Status::BadInput(source + ": \"soft_iron\" must be a 3×3 array of numbers");
  }
  if (!document.contains("radius_ut") || !document["radius_ut"].is_number() ||
      !(document["radius_ut"].get<double>() > 0.0) ||
      !std::isfinite(document["radius_ut"].get<double>())) {
    return Status::BadInput(source + ": \"radius_ut\" must be a positive number");
  }
  result.radius_ut = document["radius_ut"].get<double>();
  if (!(std::abs(result.soft_iron.determinant()) > 0.0)) {
    return Status::BadInput(source + ": \"soft_iron\" is singular");
  }
  *truth = result;
  return Status::Ok();
}

Status ReadTruthFile(const std::string& path, Calibration* truth) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::BadInput(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return ParseTruthJson(text.str(), path, truth);
}

nlohmann::ordered_json TruthToJson(const Calibration& truth, double noise_ut) {
  nlohmann::ordered_json document;
  document["offset_ut"] = {truth.offset_ut[0], truth.offset_ut[1], truth.offset_ut[2]};
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r) {
    rows.push_back({truth.soft_iron(r, 0), truth.soft_iron(r, 1), truth.soft_iron(r, 2)});
  }
  document["soft_iron"] = rows;
  document["radius_ut"] = truth.radius_ut;
  document["noise_ut"] = noise_ut;
  return document;
}

}  // namespace ironfit
