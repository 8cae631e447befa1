// The GET routes of `ironfit serve`: a device's latest calibration and its history, one
// calibration by id (as JSON, the firmware header or the samples), health and metrics.
#include <cstdint>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "service/calibration_service.h"
#include "service/service_responses.h"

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
  const std::string format =
      request.has_param("format") ? request.get_param_value("format") : "json";
  if (format != "json" && format != "header" && format != "csv") {
    return SendError(response, 400,
                     "format: '" + Printable(format) + "' is not json, header or csv");
  }
  StoredCalibration stored;
  bool found = false;
  Status status = store_->Get(id, /*with_samples=*/format == "csv", &stored, &found);
  if (!AnswerStore(status, found, "no calibration has the id " + text, response)) return;
  if (format == "header") {
    if (stored.header.empty()) {
      return SendError(response, 404,
                       "calibration " + text +
                           " has no firmware header: headers are for counts sensors (ak8963, "
                           "lis2mdl)");
    }
    response.set_content(stored.header, "text/x-c; charset=utf-8");
    return;
  }
  if (format == "csv") {
    response.set_content(stored.samples_csv, "text/csv; charset=utf-8");
    return;
  }
  Json answer;
  status = StoredToJson(stored, &answer);
  if (!status.ok()) return SendError(response, 500, status.message());
  SendJson(response, 200, answer);
}

void CalibrationService::GetHealth(const httplib::Request&, httplib::Response& response) {
  int64_t count = 0;
  const Status status = store_->Count(&count);
  if (!status.ok()) return SendError(response, HttpStatus(OutcomeOf(status)), status.message());
  SendJson(response, 200,
           {{"status", "ok"},
            {"version", IRONFIT_VERSION},
            {"schema_version", store_->schema_version()},
            {"calibrations", count}});
}

void CalibrationService::GetMetrics(const httplib::Request&, httplib::Response& response) {
  int64_t count = 0;
  if (!store_->Count(&count).ok()) count = -1;
  response.set_content(metrics_.Format(count), "text/plain; version=0.0.4; charset=utf-8");
}

}  // namespace ironfit
