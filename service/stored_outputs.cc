#include "service/stored_outputs.h"

#include <nlohmann/json.hpp>
#include <utility>

#include "io/json_format.h"
#include "pipeline/run_outputs.h"
#include "solver/quality_gates.h"

#ifndef IRONFIT_VERSION
#define IRONFIT_VERSION "unknown"
#endif

namespace ironfit {
namespace {

using Json = nlohmann::ordered_json;

constexpr const char* kTextType = "text/plain; charset=utf-8";

// The report and the autopilot files are what `fit --report`, `--ardupilot` and `--px4` write;
// a .parm and a .params are plain text that Mission Planner, MAVProxy and QGroundControl load.
constexpr StoredFormat kFormats[] = {
    {"json", "application/json; charset=utf-8", "", false, false, false},
    {"header", "text/x-c; charset=utf-8", ".h", true, false, false},
    {"csv", "text/csv; charset=utf-8", ".csv", true, false, true},
    {"html", "text/html; charset=utf-8", ".html", false, true, true},
    {"parm", kTextType, ".parm", true, true, true},
    {"params", kTextType, ".params", true, true, true},
};

// "2026-12-14T23:17:00.123Z" as FormatUtcDate writes a date, "2026-12-14 23:17:00 UTC": the
// outputs made again carry the date of the calibration, not of the request, so that they are
// the same whenever asked.
std::string StoredDate(const std::string& created_at) {
  if (created_at.size() < 19) return created_at;
  return created_at.substr(0, 10) + " " + created_at.substr(11, 8) + " UTC";
}

Status StoredGates(const Json& gates_json, QualityGates* gates) {
  for (const QualityGateName& gate : QualityGateNames()) {
    const auto found = gates_json.find(gate.name);
    if (found != gates_json.end() && found->is_number()) {
      gates->*gate.limit = found->get<double>();
      continue;
    }
    // The field model's gates (0.6.0): records stored before them keep the defaults, which
    // only act with a location, which their queries could not hold.
    const std::string name = gate.name;
    if (name == "max_field_error_percent" || name == "max_dip_error_deg") continue;
    return Status::Unavailable("the stored gates have no " + name);
  }
  return Status::Ok();
}

}  // namespace

const StoredFormat* FindStoredFormat(const std::string& name) {
  for (const StoredFormat& format : kFormats) {
    if (name == format.name) return &format;
  }
  return nullptr;
}

std::string StoredFormatNames() {
  std::string names;
  const std::size_t count = sizeof(kFormats) / sizeof(kFormats[0]);
  for (std::size_t k = 0; k < count; ++k) {
    names += (k == 0 ? "" : k + 1 == count ? " or " : ", ") + std::string(kFormats[k].name);
  }
  return names;
}

std::string ContentDisposition(int64_t id, const StoredFormat& format) {
  return std::string(format.attachment ? "attachment" : "inline") + "; filename=\"calibration-" +
         std::to_string(id) + format.extension + "\"";
}

Status StoredFitSettings(const StoredCalibration& stored, FitSettings* settings) {
  const std::string where = "calibration " + std::to_string(stored.id) + ": ";
  const Json recompute = Json::parse(stored.parameters_json, nullptr, /*allow_exceptions=*/false);
  if (recompute.is_discarded() || !recompute.is_object() || !recompute.contains("query") ||
      !recompute["query"].is_object() || !recompute.contains("gates") ||
      !recompute["gates"].is_object()) {
    return Status::Unavailable(where + "the stored query and gates are not readable");
  }
  FitParameters parameters;
  for (const auto& [name, value] : recompute["query"].items()) {
    if (name == "device") continue;
    Status status = value.is_string() ? SetFitParameter(name, value.get<std::string>(), &parameters)
                                      : Status::BadInput("parameter " + name + " is not text");
    if (!status.ok()) return Status::Unavailable(where + "the stored query: " + status.message());
  }
  QualityGates gates;
  Status status = StoredGates(recompute["gates"], &gates);
  if (status.ok()) status = MakeFitSettings(parameters, gates, settings);
  if (!status.ok()) return Status::Unavailable(where + status.message());
  return Status::Ok();
}

Status MakeStoredOutput(const StoredCalibration& stored, const StoredFormat& format,
                        const CalibrationRun& run, int compass_index, int* http_status,
                        std::string* text) {
  const std::string name = format.name;
  OutputRequest request;
  request.html_report = name == "html";
  request.ardupilot = name == "parm";
  request.px4 = name == "params";
  request.compass_index = compass_index;
  request.source = "device " + stored.device;  // As the POST named it in the header.
  request.date = StoredDate(stored.created_at);
  RunOutputs outputs;
  const Status status = FormatRunOutputs(run, request, &outputs);
  const std::string id = std::to_string(stored.id);
  if (DumpJson(outputs.calibration) != stored.calibration_json) {
    *http_status = 409;
    return Status::Unavailable("calibration " + id +
                               ": computed again from its stored samples by ironfit " +
                               IRONFIT_VERSION +
                               ", it differs from the stored calibration (made by another "
                               "version); ?format=json is the stored calibration");
  }
  if (!status.ok()) {
    *http_status = 422;  // The request is sound; this calibration has no such file.
    return Status::BadInput("calibration " + id + ": " + status.message());
  }
  *http_status = 200;
  *text = std::move(request.html_report ? outputs.html_report
                    : request.ardupilot ? outputs.ardupilot_params
                                        : outputs.px4_params);
  return Status::Ok();
}

}  // namespace ironfit
