// The GET routes of `ironfit serve`: a device's latest calibration and its history, one
// calibration by id (as JSON, the firmware header, the samples, or made again from the samples:
// the HTML report and the ArduPilot and PX4 files, stored_outputs.h), health and metrics.
#include <cstdint>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "pipeline/calibration_run.h"
#include "pipeline/fit_parameters.h"
#include "report/autopilot_params.h"
#include "service/calibration_service.h"
#include "service/service_responses.h"
#include "service/stored_outputs.h"

// Last: see calibration_service.h.
#include <httplib.h>

#ifndef IRONFIT_VERSION
#define IRONFIT_VERSION "unknown"
#endif

namespace ironfit {
namespace {

// The serial number of a /v1/devices/SERIAL/... path; false when it answered a refusal.
bool ReadDevice(const httplib::Request& request, httplib::Response& response, std::string* device) {
  *device = request.matches[1];
  const Status status = CheckDevice(*device);
  if (!status.ok()) SendError(response, HttpStatus(OutcomeOf(status)), status.message());
  return status.ok();
}

// A store's answer to a read: its failure, or 404 `missing` when nothing was found; false
// when it answered.
bool AnswerStore(const Status& status, bool found, const std::string& missing,
                 httplib::Response& response) {
  if (!status.ok()) {
    SendError(response, HttpStatus(OutcomeOf(status)), status.message());
    return false;
  }
  if (!found) SendError(response, 404, missing);
  return found;
}

// A stored output as a file: its Content-Type and a Content-Disposition filename.
void SendFile(httplib::Response& response, int64_t id, const StoredFormat& format,
              const std::string& body) {
  response.set_header("Content-Disposition", ContentDisposition(id, format));
  response.set_content(body, format.content_type);
}

// ?compass_index=N, for the autopilot files as `fit --compass_index` (0 when not given).
Status ReadCompassIndex(const httplib::Request& request, const std::string& format,
                        int* compass_index) {
  *compass_index = 0;
  if (!request.has_param("compass_index")) return Status::Ok();
  const std::string text = request.get_param_value("compass_index");
  if (text.size() != 1 || text[0] < '0' || text[0] > '9') {
    return Status::BadInput("compass_index: '" + Printable(text) + "' is not a compass number");
  }
  *compass_index = text[0] - '0';
  if (format != "parm" && format != "params") {
    return Status::BadInput("compass_index is for format=parm or format=params");
  }
  return CheckCompassIndex(*compass_index, format == "parm", format == "params");
}

// An output made again from the stored samples, or its refusal as JSON (stored_outputs.h).
void SendMadeAgain(const StoredCalibration& stored, const StoredFormat& format,
                   const CalibrationRun& run, int compass_index, httplib::Response& response) {
  int http_status = 500;
  std::string text;
  const Status status = MakeStoredOutput(stored, format, run, compass_index, &http_status, &text);
  if (!status.ok()) return SendError(response, http_status, status.message());
  SendFile(response, stored.id, format, text);
}

}  // namespace

void CalibrationService::GetLatest(const httplib::Request& request, httplib::Response& response) {
  std::string device;
  StoredCalibration stored;
  bool found = false;
  if (!ReadDevice(request, response, &device)) return;
  Status status = store_->Latest(device, /*with_samples=*/false, &stored, &found);
  if (!AnswerStore(status, found, "device " + device + " has no calibration", response)) return;
  Json answer;
  status = StoredToJson(stored, &answer);
  if (!status.ok()) return SendError(response, 500, status.message());
  response.set_header("Content-Location", LocationOf(stored.id));
  SendJson(response, 200, answer);
}

void CalibrationService::GetHistory(const httplib::Request& request, httplib::Response& response) {
  std::string device;
  std::vector<StoredCalibration> history;
  if (!ReadDevice(request, response, &device)) return;
  const Status status = store_->History(device, 0, &history);
  if (!AnswerStore(status, !history.empty(), "device " + device + " has no calibration",
                   response)) {
    return;
  }
  Json answer;
  answer["device"] = device;
  Json list = Json::array();
  for (const StoredCalibration& stored : history) {
    list.push_back({{"id", stored.id},
                    {"created_at", stored.created_at},
                    {"verdict", stored.verdict},
                    {"samples_bytes", stored.samples_bytes},
                    {"samples_stored_bytes", stored.samples_stored_bytes},
                    {"url", LocationOf(stored.id)}});
  }
  answer["calibrations"] = std::move(list);
  SendJson(response, 200, answer);
}

void CalibrationService::GetAttempts(const httplib::Request& request, httplib::Response& response) {
  std::string device;
  std::vector<StoredAttempt> attempts;
  if (!ReadDevice(request, response, &device)) return;
  const Status status = store_->Attempts(device, 0, &attempts);
  if (!AnswerStore(status, !attempts.empty(), "device " + device + " has no refused request",
                   response)) {
    return;
  }
  Json answer;
  answer["device"] = device;
  Json list = Json::array();
  for (const StoredAttempt& attempt : attempts) {
    Json query = Json::parse(attempt.query_json, nullptr, /*allow_exceptions=*/false);
    list.push_back({{"id", attempt.id},
                    {"created_at", attempt.created_at},
                    {"status", attempt.http_status},
                    {"error", attempt.reason},
                    {"query", query.is_discarded() ? Json(attempt.query_json) : query},
                    {"samples_bytes", attempt.samples_bytes},
                    {"samples_kept", attempt.samples_kept}});
  }
  answer["attempts"] = std::move(list);
  SendJson(response, 200, answer);
}

void CalibrationService::GetCalibration(const httplib::Request& request,
                                        httplib::Response& response) {
  const std::string text = request.matches[1];
  int64_t id = 0;
  bool number = !text.empty() && text.size() <= 18;
  for (char c : text) {
    number = number && c >= '0' && c <= '9';
    if (number) id = id * 10 + (c - '0');
  }
  if (!number)
    return SendError(response, 404, "no calibration has the id '" + Printable(text) + "'");
  const std::string format_name =
      request.has_param("format") ? request.get_param_value("format") : "json";
  const StoredFormat* format = FindStoredFormat(format_name);
  if (format == nullptr) {
    return SendError(response, 400,
                     "format: '" + Printable(format_name) + "' is not " + StoredFormatNames());
  }
  int compass_index = 0;
  Status status = ReadCompassIndex(request, format_name, &compass_index);
  if (!status.ok()) return SendError(response, 400, status.message());
  StoredCalibration stored;
  bool found = false;
  status = store_->Get(id, format->needs_samples, &stored, &found);
  if (!AnswerStore(status, found, "no calibration has the id " + text, response)) return;
  if (format->made_again) {
    FitSettings settings;
    CalibrationRun run;
    status = StoredFitSettings(stored, &settings);
    if (!status.ok()) return SendError(response, 500, status.message());
    // The stored samples calibrated again, in a fit slot as a POST is (stored_outputs.h).
    double fit_seconds = 0.0;  // A read: not a fit of the metric's.
    if (!Calibrate(stored.samples_csv, settings, &run, response, &fit_seconds)) return;
    return SendMadeAgain(stored, *format, run, compass_index, response);
  }
  if (format_name == "header" && stored.header.empty()) {
    return SendError(response, 404,
                     "calibration " + text +
                         " has no firmware header: it was stored by an ironfit that made none "
                         "for its sensor");
  }
  if (format_name == "header" || format_name == "csv") {
    return SendFile(response, stored.id, *format,
                    format_name == "header" ? stored.header : stored.samples_csv);
  }
  Json answer;
  status = StoredToJson(stored, &answer);
  if (!status.ok()) return SendError(response, 500, status.message());
  SendJson(response, 200, answer);
}

void CalibrationService::GetHealth(const httplib::Request&, httplib::Response& response) {
  // The store's real state: 503 with its reason whenever a POST could not be stored now.
  const StoreHealth health = store_->Health();
  Json answer = {{"status", health.state},
                 {"version", IRONFIT_VERSION},
                 {"schema_version", store_->schema_version()},
                 {"calibrations", health.calibrations},
                 {"free_bytes", health.free_bytes}};
  if (!health.ok) {
    answer["error"] = health.message;
    response.set_header("Retry-After", "60");
  }
  SendJson(response, health.ok ? 200 : HttpStatus(Outcome::kUnavailable), answer);
}

void CalibrationService::GetMetrics(const httplib::Request&, httplib::Response& response) {
  int64_t count = 0;
  if (!store_->Count(&count).ok()) count = -1;
  response.set_content(metrics_.Format(count), "text/plain; version=0.0.4; charset=utf-8");
}

}  // namespace ironfit
