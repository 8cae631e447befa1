#include "service/service_responses.h"

#include "common/outcome.h"
#include "common/utf8.h"
#include "io/json_format.h"

// Last: see calibration_service.h.
#include <httplib.h>

namespace ironfit {
namespace {

constexpr const char* kJsonType = "application/json; charset=utf-8";
constexpr std::size_t kMaxDeviceLength = 64;

void SendErrorBody(httplib::Response& response, int http_status, const std::string& message,
                   const int* exit_status) {
  Json body;
  body["error"] = message;
  if (exit_status != nullptr) body["exit_status"] = *exit_status;
  SendJson(response, http_status, body);
}

}  // namespace

void SendJson(httplib::Response& response, int http_status, const Json& body) {
  response.status = http_status;
  response.set_content(FormatJson(body), kJsonType);
}

void SendError(httplib::Response& response, int http_status, const std::string& message) {
  SendErrorBody(response, http_status, message, nullptr);
}

void SendRefusal(httplib::Response& response, const Status& status) {
  const Outcome outcome = OutcomeOf(status);
  const int exit_status = ExitStatus(outcome);
  SendErrorBody(response, HttpStatus(outcome), status.message(), &exit_status);
}

Status CheckDevice(const std::string& device) {
  if (device.empty()) {
    return Status::BadInput("the device parameter is missing: POST /v1/calibrations?device=SERIAL");
  }
  bool plain = device.size() <= kMaxDeviceLength;
  for (char c : device) {
    plain = plain && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '-' || c == '_' || c == '.' || c == ':');
  }
  if (!plain) {
    return Status::BadInput("device: a serial number is 1 to 64 letters, digits or - _ . :");
  }
  return Status::Ok();
}

// The one rule for showing outside text (common/utf8.h), bounded: a client's path or
// parameter may be long, and answers and log lines echo at most 200 bytes of it.
std::string Printable(const std::string& text) { return PrintableUtf8(text, 200); }

std::string RouteTemplate(const std::string& path) {
  const auto starts = [&](const char* prefix) { return path.rfind(prefix, 0) == 0; };
  const auto ends = [&](const std::string& suffix) {
    return path.size() > suffix.size() &&
           path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (path == kPostRoute || path == "/healthz" || path == "/metrics") return path;
  if (starts("/v1/calibrations/")) return "/v1/calibrations/{id}";
  if (starts("/v1/devices/") && ends("/calibrations")) return "/v1/devices/{serial}/calibrations";
  if (starts("/v1/devices/") && ends("/calibration")) return "/v1/devices/{serial}/calibration";
  if (starts("/v1/devices/") && ends("/attempts")) return "/v1/devices/{serial}/attempts";
  return "";
}

std::string RouteOf(const httplib::Request& request) {
  std::string route = RouteTemplate(request.path);
  if (route.empty()) route = "other";
  const std::string& method = request.method;
  const bool known_method = method == "GET" || method == "POST" || method == "HEAD" ||
                            method == "PUT" || method == "DELETE" || method == "PATCH" ||
                            method == "OPTIONS";
  return (known_method ? method : std::string("OTHER")) + " " + route;
}

Status StoredToJson(const StoredCalibration& stored, Json* out) {
  Json calibration = Json::parse(stored.calibration_json, nullptr, /*allow_exceptions=*/false);
  if (calibration.is_discarded() || !calibration.is_object()) {
    return Status::Unavailable("calibration " + std::to_string(stored.id) +
                               ": the stored calibration is not JSON");
  }
  StoredToJson(stored, std::move(calibration), out);
  return Status::Ok();
}

void StoredToJson(const StoredCalibration& stored, Json calibration, Json* out) {
  *out = Json::object();
  (*out)["id"] = stored.id;
  (*out)["device"] = stored.device;
  (*out)["created_at"] = stored.created_at;
  (*out)["verdict"] = stored.verdict;
  // What the calibration was computed from, so that anyone can compute it again: the query
  // as sent and the server's gates (the samples: ?format=csv).
  Json request = Json::parse(stored.parameters_json, nullptr, /*allow_exceptions=*/false);
  if (!request.is_discarded()) (*out)["request"] = std::move(request);
  for (auto& [key, value] : calibration.items()) (*out)[key] = std::move(value);
}

std::string LocationOf(int64_t id) { return "/v1/calibrations/" + std::to_string(id); }

}  // namespace ironfit
